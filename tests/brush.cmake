# Brush textures and brush shapes (reference/brush.h): made by filtering, summed areas, nested
# mipmap levels, symmetry.
aa_add_test(test_brush test_brush.cpp LIBS aa_reference)
