# The `voxplore` binary: the desktop application and the headless subcommands.

# What the subcommands share: argument parsing and the progress bar.
add_library(voxplore_cli_common STATIC cli_args.cpp cli_time.cpp progress_bar.cpp turntable.cpp)
target_include_directories(voxplore_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore_cli_common PUBLIC voxplore::renderer PRIVATE voxplore::warnings)

# The research tools (bench, accuracy, quadrature; the kernel micro-benchmarks).
add_subdirectory(bench)

# The headless subcommands: info, render, compare, generate, and bench from voxplore_bench.
add_library(voxplore_cli STATIC cli.cpp cli_dicom.cpp cli_info.cpp)
target_link_libraries(voxplore_cli PUBLIC voxplore_cli_common voxplore_bench
                      PRIVATE voxplore::warnings)
target_compile_definitions(voxplore_cli PRIVATE VOXPLORE_VERSION="${PROJECT_VERSION}")

# The desktop application's window (a library so the GUI tests drive the real window).
add_library(voxplore_gui STATIC gui.cpp animation_export.cpp main_window.cpp main_window_animation.cpp
            main_window_cut.cpp main_window_view.cpp main_window_slices.cpp main_window_measure.cpp
            measure_tool.cpp cursor_probe.cpp
            autosave.cpp camera_control.cpp file_memory.cpp
            help.cpp screenshot_export.cpp volume_loader.cpp step_loader.cpp main_window_time.cpp)
set_target_properties(voxplore_gui PROPERTIES AUTOMOC ON)
target_include_directories(voxplore_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore_gui PUBLIC voxplore::widgets voxplore_cli_common Qt6::Widgets Qt6::Concurrent PRIVATE voxplore::warnings)
target_compile_definitions(voxplore_gui PRIVATE VOXPLORE_VERSION="${PROJECT_VERSION}")

add_executable(voxplore main.cpp)
target_link_libraries(voxplore PRIVATE voxplore_cli voxplore_gui voxplore::warnings)
set_target_properties(voxplore PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS voxplore RUNTIME DESTINATION bin)
