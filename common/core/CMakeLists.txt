add_library(aa_core STATIC atomic_file.cpp memory.cpp worker.cpp)
target_include_directories(aa_core PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(aa_core PUBLIC Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
