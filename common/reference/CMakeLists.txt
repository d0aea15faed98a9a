# The software reference rasterizer: exact area sampling, GL point-sampling emulation and
# filtered area sampling of a Scene. No GL here: it is the independent side of every check.
# The window transform and the front-to-back order come from aa_geometry (common/geometry/).
add_library(aa_reference STATIC coverage.cpp exact.cpp filtered.cpp emulate.cpp
            procedural.cpp motion.cpp composite.cpp saturate.cpp brush.cpp)
target_link_libraries(aa_reference PUBLIC aa_geometry aa_scene aa_image aa_core glm::glm)
