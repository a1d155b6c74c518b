# voxplore::renderer — the Qt-free library: volumes and readers, transfer functions, cameras,
# renderers, procedural volumes and sessions.
add_library(voxplore_renderer
  bvh/bvh.cpp
  kernels/dispatch.cpp
  kernels/leaf_spans_scalar.cpp
  kernels/leaf_spans_simd.cpp
  kernels/march_scalar.cpp
  kernels/march_simd.cpp
  kernels/project_simd.cpp
  kernels/ray_setup.cpp
  kernels/ray_setup_simd.cpp
  render/arena.cpp
  render/classify.cpp
  render/clip.cpp
  render/fast_renderer.cpp
  render/kernel_binding.cpp
  render/leaf_blocks.cpp
  render/packet_iso.cpp
  render/packet_setup.cpp
  render/packet_tracer.cpp
  render/progressive.cpp
  render/tf_tables.cpp
  core/atomic_file.cpp
  core/camera.cpp
  core/orientation.cpp
  core/file_info.cpp
  core/lighting.cpp
  core/mapped_file.cpp
  core/image.cpp
  core/parse.cpp
  core/transfer_function.cpp
  core/volume.cpp
  io/dicom.cpp
  io/dicom_geometry.cpp
  io/dicom_header.cpp
  io/dicom_pixels.cpp
  io/dicom_scan.cpp
  io/dicom_time.cpp
  io/file_util.cpp
  io/hdf5_checks.cpp
  io/hdf5_data.cpp
  io/hdf5_datasets.cpp
  io/hdf5_file.cpp
  io/hdf5_reader.cpp
  io/hdf5_spacing.cpp
  io/hdf5_types.cpp
  io/image_io.cpp
  io/isolate.cpp
  io/metaimage.cpp
  io/metaimage_header.cpp
  io/netcdf.cpp
  io/netcdf_classic.cpp
  io/netcdf_coords.cpp
  io/netcdf_data.cpp
  io/netcdf_plan.cpp
  io/netcdf_vars.cpp
  io/nifti.cpp
  io/ome_xml.cpp
  io/nrrd.cpp
  io/procedural_nrrd.cpp
  io/raw.cpp
  io/raw_import.cpp
  io/spatial_unit.cpp
  io/tiff_stack_reader.cpp
  io/time_series.cpp
  io/series_range.cpp
  io/volume_io.cpp
  io/volume_ops.cpp
  io/vtk_legacy.cpp
  io/vtk_xml.cpp
  io/vtk_xml_data.cpp
  procedural/procedural.cpp
  render/frame.cpp
  render/quality.cpp
  render/opaque_slices.cpp
  render/reference_renderer.cpp
  render/slice.cpp
  session/session.cpp
)
add_library(voxplore::renderer ALIAS voxplore_renderer)
target_include_directories(voxplore_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxplore_renderer
  PUBLIC glm::glm nlohmann_json::nlohmann_json TBB::tbb Threads::Threads
  PRIVATE voxplore::warnings ZLIB::ZLIB PkgConfig::OIIO hdf5::hdf5 PkgConfig::HWY EXPAT::EXPAT
          PkgConfig::NETCDF gdcmMSFF)
# The potential's row loop vectorises only when sqrt need not set errno (its argument is > 0).
set_source_files_properties(procedural/procedural.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# The range scan's float loop vectorises through its `omp simd` reductions (no OpenMP runtime).
set_source_files_properties(core/volume.cpp PROPERTIES COMPILE_OPTIONS -fopenmp-simd)
# The SIMD kernels and their scalar twins must round as the scalar definitions do: ray set-up and
# leaf spans bit for bit (but for the leaf spans' prefetch box, a hint), the march kernels with every fused multiply-add written out
# (hn::MulAdd) and no other. So no multiply and add may be fused into one rounding behind the
# code's back (GCC contracts them for FMA targets unless told not to).
set_source_files_properties(kernels/ray_setup.cpp kernels/ray_setup_simd.cpp
                            kernels/leaf_spans_scalar.cpp kernels/leaf_spans_simd.cpp
                            kernels/march_scalar.cpp kernels/march_simd.cpp kernels/project_simd.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The fuzz build (VOXPLORE_FUZZ_PLAIN_KERNELS): the fuzzers exercise the readers and the option
# parsing, not the per-ISA kernels, yet clang with ASan, UBSan and coverage takes longer over the
# Highway kernels than over all the rest together (the baseline target alone, Highway's EMU128
# emulation on plain x86-64, is the slowest of them to instrument). So there the kernels are built
# for that one target (HWY_COMPILE_ONLY_STATIC, in every file that includes Highway, so that the
# dispatch tables and SupportedAndGeneratedTargets() agree: dispatch has the one entry, the SIMD
# target reported is EMU128) and without instrumentation; faults in the rest stay caught.
if(VOXPLORE_FUZZ_PLAIN_KERNELS)
  target_compile_definitions(voxplore_renderer PRIVATE HWY_COMPILE_ONLY_STATIC=1)
  set_property(SOURCE kernels/march_simd.cpp kernels/project_simd.cpp kernels/ray_setup_simd.cpp
                      kernels/leaf_spans_simd.cpp
               APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=address,undefined,fuzzer-no-link)
endif()
