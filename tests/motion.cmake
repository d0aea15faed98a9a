# Scene motion (rotation and translation over the shutter) and the reference's time integral.
aa_add_test(test_scene_motion test_scene_motion.cpp LIBS aa_scene)
aa_add_test(test_reference_motion test_reference_motion.cpp LIBS aa_reference)
