add_library(aa_image STATIC image_io.cpp compare.cpp codec_loader.cpp)
target_link_libraries(aa_image PUBLIC aa_core glm::glm nlohmann_json::nlohmann_json
                               PRIVATE ${CMAKE_DL_LIBS})

# OpenImageIO is linked into this module alone, opened on the first image read or write
# (codec.h): programs that touch no image file start without its ~260 libraries.
add_library(aa_image_oiio MODULE codec_oiio.cpp)
target_include_directories(aa_image_oiio PRIVATE ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(aa_image_oiio PRIVATE glm::glm OpenImageIO::OpenImageIO)
set_target_properties(aa_image_oiio PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
  POSITION_INDEPENDENT_CODE ON)
# Every program that can read or write images needs the module built beside it.
add_dependencies(aa_image aa_image_oiio)
