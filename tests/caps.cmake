# Line caps (Primitive::caps) in the reference: exact areas of butt, square and round ends, the
# union of a round-capped line's parts in every renderer, and its footprint (tests/test_caps.cpp).
aa_add_test(test_caps test_caps.cpp LIBS aa_reference)
