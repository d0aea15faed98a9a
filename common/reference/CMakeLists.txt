# The software reference rasterizer: exact area sampling, GL point-sampling emulation and
# filtered area sampling of a Scene. No GL here: it is the independent side of every check.
add_library(aa_reference STATIC window.cpp coverage.cpp exact.cpp filtered.cpp emulate.cpp
            procedural.cpp motion.cpp composite.cpp depth_order.cpp saturate.cpp brush.cpp)
target_link_libraries(aa_reference PUBLIC aa_scene aa_image aa_core glm::glm)
