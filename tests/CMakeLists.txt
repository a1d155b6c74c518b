include(GoogleTest)

# One test executable per area of the source tree; each GoogleTest case is its own ctest test.
function(voxplore_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE voxplore::renderer voxplore::warnings GTest::gtest_main ${T_LIBS})
  set(label unit)
  if(T_LABELS)
    set(label ${T_LABELS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${label}")
endfunction()

# Small valid files of every format, shared by the malformed-file corpus and the fuzz seeds.
add_library(voxplore_test_files STATIC sample_files.cpp io/dicom_writer.cpp)
target_include_directories(voxplore_test_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/io)
target_link_libraries(voxplore_test_files PUBLIC voxplore::renderer GTest::gtest
                      PRIVATE voxplore::warnings hdf5::hdf5 PkgConfig::OIIO ZLIB::ZLIB
                              PkgConfig::NETCDF gdcmMSFF)

voxplore_test(core_tests SOURCES
  core/atomic_file_test.cpp
  core/camera_test.cpp
  core/transfer_function_test.cpp
  core/volume_test.cpp
  core/image_test.cpp)

voxplore_test(io_tests SOURCES
  io/nrrd_test.cpp
  io/metaimage_test.cpp
  io/orientation_test.cpp
  io/netcdf_test.cpp
  io/dicom_test.cpp
  io/dicom_time_test.cpp
  io/nifti_test.cpp
  io/time_series_test.cpp
  io/raw_test.cpp
  io/mapped_load_test.cpp
  io/raw_import_test.cpp
  io/spatial_unit_test.cpp
  io/malformed_test.cpp
  io/malformed_corpus_test.cpp
  io/malformed_metaimage_test.cpp
  io/malformed_dicom_test.cpp
  io/hdf5_reader_test.cpp
  io/hdf5_series_test.cpp
  io/series_range_test.cpp
  io/isolate_test.cpp
  io/write_failure_test.cpp
  io/image_io_test.cpp
  io/tiff_stack_reader_test.cpp
  io/ome_tiff_test.cpp
  io/vtk_test.cpp
  LIBS hdf5::hdf5 PkgConfig::OIIO ZLIB::ZLIB PkgConfig::NETCDF voxplore_test_files)
target_compile_definitions(io_tests PRIVATE VOXPLORE_FUZZ_CRASHES="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/crashes")

# Label unit_tsan (matched by -L unit and -L tsan): the renderer and session tests, which the
# tsan preset runs under ThreadSanitizer: they hold every thread the program starts (the tile
# scheduler, progressive refinement, cancellation, autosave, the command line's render).
voxplore_test(render_tests LABELS unit_tsan SOURCES
  bvh/bvh_test.cpp
  kernels/addressing_test.cpp
  kernels/leaf_spans_test.cpp
  kernels/march_test.cpp
  kernels/project_test.cpp
  kernels/ray_setup_test.cpp
  render/classify_test.cpp
  render/exact_tables_test.cpp
  render/leaf_blocks_test.cpp
  render/mode_test.cpp
  render/clip_test.cpp
  render/opaque_slices_test.cpp
  render/fast_renderer_test.cpp
  render/quality_test.cpp
  render/sampling_limits_test.cpp
  render/progressive_test.cpp
  render/reference_analytic_test.cpp
  render/reference_geometry_test.cpp
  render/orientation_render_test.cpp
  procedural/procedural_test.cpp)

# The numerical stress suite: degenerate cameras, data, TFs, sampling, lighting (label stress).
voxplore_test(stress_tests LABELS stress SOURCES render/stress_test.cpp)

voxplore_test(session_tests LABELS unit_tsan SOURCES
  session/session_test.cpp
  session/session_safety_test.cpp
  session/session_slices_test.cpp
  cli/cli_test.cpp
  LIBS voxplore_cli ZLIB::ZLIB PkgConfig::NETCDF voxplore_test_files)

# The command line on each file format, and the benchmark: the same threads as session_tests
# and render_tests, so not run again under ThreadSanitizer.
voxplore_test(cli_tests SOURCES
  cli/vtk_cli_test.cpp
  cli/netcdf_cli_test.cpp
  cli/cli_slices_test.cpp
  cli/cli_time_test.cpp
  cli/dicom_cli_test.cpp
  cli/every_format_cli_test.cpp
  bench/bench_test.cpp
  LIBS voxplore_cli ZLIB::ZLIB PkgConfig::NETCDF hdf5::hdf5 PkgConfig::OIIO voxplore_test_files)

# The real binary end to end: generate -> info -> render -> compare, and a session round trip.
add_test(NAME cli.EndToEnd
         COMMAND ${CMAKE_COMMAND} -DVOXPLORE=$<TARGET_FILE:voxplore>
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/e2e -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/end_to_end.cmake)
set_tests_properties(cli.EndToEnd PROPERTIES LABELS e2e)

# The desktop application (QtTest, offscreen platform): real window, widgets and renderer.
add_executable(gui_tests
  gui/gui_main.cpp
  gui/gui_widgets_test.cpp
  gui/gui_window_test.cpp
  gui/gui_interaction_test.cpp
  gui/gui_layout_test.cpp
  gui/gui_file_test.cpp
  gui/gui_cut_test.cpp
  gui/gui_view_test.cpp
  gui/gui_slice_test.cpp
  gui/gui_crop_test.cpp
  gui/gui_slice_display_test.cpp
  gui/gui_measure_test.cpp
  gui/gui_time_test.cpp
  gui/gui_opaque_slices_test.cpp)
set_target_properties(gui_tests PROPERTIES AUTOMOC ON)
target_link_libraries(gui_tests PRIVATE voxplore_gui voxplore_cli voxplore::warnings Qt6::Test hdf5::hdf5
                      PkgConfig::NETCDF voxplore_test_files)
add_test(NAME gui.MainWindow COMMAND gui_tests)
set_tests_properties(gui.MainWindow PROPERTIES LABELS gui ENVIRONMENT "QT_QPA_PLATFORM=offscreen" TIMEOUT 600)

# The real binary's command line opens a raw file with --raw (and refuses a bad one).
add_test(NAME gui.RawCommandLine
         COMMAND ${CMAKE_COMMAND} -DVOXPLORE=$<TARGET_FILE:voxplore>
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/raw-command-line
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/gui/raw_command_line.cmake)
set_tests_properties(gui.RawCommandLine PROPERTIES LABELS gui TIMEOUT 300
                     ENVIRONMENT "QT_QPA_PLATFORM=offscreen")

# The real binary's window under a virtual X server: opens the built-in sample, converges,
# answers camera input, grabs itself (the grab is left in the build folder, not committed).
find_program(XVFB_RUN xvfb-run)
if(XVFB_RUN)
  add_test(NAME gui.SmokeXvfb
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1600x1000x24" $<TARGET_FILE:voxplore>
                   --smoke-test ${CMAKE_CURRENT_BINARY_DIR}/smoke-window.png)
  set_tests_properties(gui.SmokeXvfb PROPERTIES LABELS gui TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "\"interactions\": \\[\\{\"first_tile_ms\"")
endif()

# The Debian package: dependencies, desktop file, icon, MIME type, AppStream metadata.
add_test(NAME package.Deb COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/packaging/check_deb.cmake)
set_tests_properties(package.Deb PROPERTIES LABELS package TIMEOUT 300)

# The tree follows its .clang-format (label format).
find_program(CLANG_FORMAT NAMES clang-format-14)
add_test(NAME format.ClangFormat
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DCLANG_FORMAT=${CLANG_FORMAT}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/format/check_format.cmake)
set_tests_properties(format.ClangFormat PROPERTIES LABELS format)

# renderer/'s folders include each other only along its layering graph (label layering).
add_test(NAME layering.Includes
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.cmake)
set_tests_properties(layering.Includes PROPERTIES LABELS layering)

add_subdirectory(fuzz)
