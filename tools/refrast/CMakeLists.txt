# refrast: the reference rasterizer (common/reference) on the command line.
add_executable(refrast main.cpp)
target_link_libraries(refrast PRIVATE aa_reference aa_patterns CLI11::CLI11)
