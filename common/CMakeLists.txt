# One folder per concern; each builds one static library aa_<folder>.
add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(image)
add_subdirectory(geometry)
add_subdirectory(reference)
add_subdirectory(patterns)
add_subdirectory(gl)
add_subdirectory(app)
