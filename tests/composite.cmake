# The compositing reference (reference/composite.h): coverage as alpha blended in draw order,
# and the beam model.
aa_add_test(test_composite test_composite.cpp LIBS aa_reference)
