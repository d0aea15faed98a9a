# The procedural grating of reference/procedural.h (multisample's interior-aliasing study).
aa_add_test(test_reference_procedural test_reference_procedural.cpp LIBS aa_reference)
