# The saturate model of polygon antialiasing (common/reference/saturate.h).
aa_add_test(test_reference_saturate test_reference_saturate.cpp LIBS aa_reference)
