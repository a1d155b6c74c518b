# The desktop application opens a raw file given with --raw on its command line (no dialog),
# and refuses a bad --raw with one sentence. The window runs its smoke test (open, converge,
# five camera inputs, a grab) on the offscreen platform, with settings and data in the work
# folder so the user's are not touched.
# Run by ctest as: cmake -DVOXPLORE=<binary> -DWORK=<folder> -P raw_command_line.cmake
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(env ${CMAKE_COMMAND} -E env XDG_CONFIG_HOME=${WORK}/config XDG_DATA_HOME=${WORK}/data
        XDG_RUNTIME_DIR=${WORK}/runtime)
file(MAKE_DIRECTORY "${WORK}/runtime")

# 32 x 32 x 32 uint8 voxels: 32 distinct bytes along x, repeated.
string(REPEAT "ABCDEFGHIJKLMNOPQRSTUVWXYZ[\\]^_`" 1024 voxels)
file(WRITE "${WORK}/scan.raw" "${voxels}")
file(SIZE "${WORK}/scan.raw" size)
if(NOT size EQUAL 32768)
  message(FATAL_ERROR "the raw file has ${size} bytes, not 32768")
endif()

execute_process(COMMAND ${env} ${VOXPLORE} ${WORK}/scan.raw --raw 32x32x32:uint8:1,1,2
                        --smoke-test ${WORK}/grab.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "\"interactions\": \\[\\{\"first_tile_ms\"")
  message(FATAL_ERROR "voxplore scan.raw --raw did not open and render (${rc}):\n${out}\n${err}")
endif()
if(NOT EXISTS "${WORK}/grab.png")
  message(FATAL_ERROR "the smoke test wrote no grab")
endif()

# The --raw before the file works the same.
execute_process(COMMAND ${env} ${VOXPLORE} --raw 32x32x32:uint8 ${WORK}/scan.raw
                        --smoke-test ${WORK}/grab2.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "voxplore --raw ... scan.raw failed (${rc}):\n${out}\n${err}")
endif()

# A layout the file cannot hold: one sentence naming the file, exit 2, no hang.
execute_process(COMMAND ${env} ${VOXPLORE} ${WORK}/scan.raw --raw 64x64x64:uint8
                        --smoke-test ${WORK}/grab3.png
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "scan.raw")
  message(FATAL_ERROR "a raw file too small was not refused clearly (${rc}): ${err}")
endif()

# A bad descriptor, and --raw without a file, are refused before the window opens.
execute_process(COMMAND ${env} ${VOXPLORE} ${WORK}/scan.raw --raw 32x32:uint8
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "NXxNYxNZ")
  message(FATAL_ERROR "a bad --raw was not refused clearly (${rc}): ${err}")
endif()
execute_process(COMMAND ${env} ${VOXPLORE} --raw 32x32x32:uint8 RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "give the raw file")
  message(FATAL_ERROR "--raw without a file was not refused clearly (${rc}): ${err}")
endif()

# --channel without a number, or without a file, is refused before the window opens.
execute_process(COMMAND ${env} ${VOXPLORE} ${WORK}/scan.raw --channel x
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--channel needs a channel number from 0 to 4095")
  message(FATAL_ERROR "a bad --channel was not refused clearly (${rc}): ${err}")
endif()
execute_process(COMMAND ${env} ${VOXPLORE} --channel 1 RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "give the TIFF stack to open")
  message(FATAL_ERROR "--channel without a file was not refused clearly (${rc}): ${err}")
endif()
