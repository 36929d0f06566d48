# The offline toolchain: exceptions allowed, caught at the CLI boundary. One library per part.
add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(quantize)
add_subdirectory(nnet)
add_subdirectory(export)
add_subdirectory(sim)
