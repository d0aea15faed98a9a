# The window-space geometry both sides of every check need: object -> window transform with
# near/far clipping, depth planes, the front-to-back order. No GL and no reference here: aa_gl
# and aa_reference both link it, and tests/test_geometry.cpp checks it on its own.
add_library(aa_geometry STATIC window.cpp depth_order.cpp)
target_link_libraries(aa_geometry PUBLIC aa_scene aa_core glm::glm)
