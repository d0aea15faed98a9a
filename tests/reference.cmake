# The software reference rasterizer: hand-computed cases, independent exact computations,
# GL point-sampling emulation, filtered area sampling, and the refrast command line.
aa_add_test(test_reference test_reference.cpp test_reference_independent.cpp
            test_reference_emulate.cpp test_reference_filtered.cpp test_reference_cli.cpp
            test_reference_fastpath.cpp
            LIBS aa_reference)
add_dependencies(test_reference refrast) # test_reference_cli.cpp runs it
