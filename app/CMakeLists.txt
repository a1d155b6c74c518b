# The `voxplore` binary: the desktop application and the headless subcommands.
add_library(voxplore_cli STATIC accuracy.cpp bench.cpp cli.cpp cli_args.cpp progress_bar.cpp quadrature.cpp)
target_include_directories(voxplore_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Qt's painter draws the accuracy plot (no hand-written image encoder).
target_link_libraries(voxplore_cli PUBLIC voxplore::renderer PRIVATE voxplore::warnings Qt6::Gui)
target_compile_definitions(voxplore_cli PRIVATE VOXPLORE_VERSION="${PROJECT_VERSION}")

# The desktop application's window (a library so the GUI tests drive the real window).
add_library(voxplore_gui STATIC gui.cpp main_window.cpp autosave.cpp camera_control.cpp file_memory.cpp
            help.cpp screenshot_export.cpp volume_loader.cpp)
set_target_properties(voxplore_gui PROPERTIES AUTOMOC ON)
target_include_directories(voxplore_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore_gui PUBLIC voxplore::widgets Qt6::Widgets Qt6::Concurrent PRIVATE voxplore::warnings)
target_compile_definitions(voxplore_gui PRIVATE VOXPLORE_VERSION="${PROJECT_VERSION}")

add_executable(voxplore main.cpp)
target_link_libraries(voxplore PRIVATE voxplore_cli voxplore_gui voxplore::warnings)
set_target_properties(voxplore PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS voxplore RUNTIME DESTINATION bin)

# Google Benchmark micro-benchmarks of the kernels (not part of ctest: speed is measured, not tested).
find_package(benchmark REQUIRED)
add_executable(voxplore-microbench microbench.cpp layout_bench.cpp)
# layout_bench.cpp re-includes itself once per SIMD target (Highway foreach_target).
target_include_directories(voxplore-microbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore-microbench PRIVATE voxplore::renderer voxplore::warnings benchmark::benchmark
                                                  PkgConfig::HWY)
set_target_properties(voxplore-microbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
