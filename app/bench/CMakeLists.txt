# The research tools: `voxplore bench` (the fast renderer's figures, the paper's table, time
# against error, the quadrature study), linked into the one voxplore binary, and the kernels'
# micro-benchmarks. Only the accuracy report's plot draws with Qt (accuracy_plot.cpp).
add_library(voxplore_bench STATIC bench.cpp accuracy.cpp accuracy_plot.cpp quadrature.cpp
            scenes.cpp series_bench.cpp)
target_include_directories(voxplore_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(voxplore_bench PUBLIC voxplore_cli_common PRIVATE voxplore::warnings Qt6::Gui)

# Google Benchmark micro-benchmarks of the kernels (not part of ctest: speed is measured, not
# tested).
find_package(benchmark REQUIRED)
add_executable(voxplore-microbench microbench.cpp layout_bench.cpp)
# layout_bench.cpp re-includes itself once per SIMD target (Highway foreach_target).
target_include_directories(voxplore-microbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore-microbench PRIVATE voxplore::renderer voxplore::warnings
                                                  benchmark::benchmark PkgConfig::HWY)
set_target_properties(voxplore-microbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
