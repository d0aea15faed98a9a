# perf_targets: the suite's performance targets as ratios measured in one run (see main.cpp).
add_executable(perf_targets main.cpp)
# The measurements call the techniques themselves (samples/<name>/technique.h). Listed before
# aa_reference: texture_brush's technique makes its brushes with reference/brush.h, and a static
# library must come before the one that resolves its symbols.
target_link_libraries(perf_targets PRIVATE ${AA_TECHNIQUE_LIBS} aa_gl aa_reference aa_patterns
                      aa_scene aa_image aa_core nlohmann_json::nlohmann_json CLI11::CLI11)
