# The geometry module both sides use (common/geometry/): the window transform, near/far
# clipping, depth planes and the front-to-back order, against hand-computed values. It links
# aa_geometry alone: neither GL nor the reference takes part.
aa_add_test(test_geometry test_geometry.cpp LIBS aa_geometry)
