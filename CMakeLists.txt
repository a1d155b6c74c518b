cmake_minimum_required(VERSION 3.25)
project(Voxplore VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "CPU volume rendering of scientific data with a coherent packet BVH")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VOXPLORE_WERROR "Treat warnings as errors" OFF)
option(VOXPLORE_BUILD_TESTS "Build the tests" ON)
option(VOXPLORE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VOXPLORE_TSAN "Build with ThreadSanitizer" OFF)
option(VOXPLORE_FUZZ "Build the fuzz targets as libFuzzer binaries (clang; preset fuzz)" OFF)
option(VOXPLORE_FUZZ_PLAIN_KERNELS
       "Compile the Highway kernels for the baseline target only and without sanitizers (preset fuzz)"
       OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# One INTERFACE target carries the warning flags for every target of ours.
add_library(voxplore_warnings INTERFACE)
add_library(voxplore::warnings ALIAS voxplore_warnings)
target_compile_options(voxplore_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${VOXPLORE_WERROR}>:-Werror>)

if(VOXPLORE_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(VOXPLORE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(VOXPLORE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
# expat: the XML of VTK ImageData (.vti) files.
find_package(EXPAT REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
# GDCM: DICOM series. Its config file only defines imported targets (gdcmMSFF and the libraries
# under it); VTK comes in only through its UseGDCM.cmake (GDCM_USE_FILE), which is not included,
# so nothing of VTK is looked for or linked.
find_package(GDCM 3.0 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HWY REQUIRED IMPORTED_TARGET libhwy)
# Debian 12's OpenImageIO CMake package names tool binaries of another package (openimageio-tools)
# and fails without them; its pkg-config file is complete.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# libnetcdf: NetCDF volumes (classic, 64-bit offset, CDF5 and NetCDF-4).
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)

find_package(Qt6 6.2 REQUIRED COMPONENTS Widgets Concurrent Test)

add_subdirectory(renderer)
add_subdirectory(widgets)
add_subdirectory(app)
include(packaging/package.cmake)

if(VOXPLORE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
