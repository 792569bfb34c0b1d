cmake_minimum_required(VERSION 3.25)
project(vmpc VERSION 0.1.0 LANGUAGES C CXX)

# vmpc: visual model-predictive control with registration-based retrying
# (Ebert et al., "Robustness via Retrying", CoRL 2018).  See README.md.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(VMPC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VMPC_BUILD_BENCH "Build the benchmarks under tools/bench" ON)
option(VMPC_WITH_ROS "Build the Sawyer backend (ROS 1, roscpp)" OFF)

# Unity builds: each target's sources compiled a batch at a time, so that
# LibTorch's headers (~13 s of a 15-25 s translation unit) are parsed once a
# batch rather than once a file (docs/development.md, "Build time").
# -DCMAKE_UNITY_BUILD=OFF for one file per translation unit (quicker rebuilds
# of one edited file).
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8 CACHE STRING "Sources per unity translation unit")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Dependencies, all from Debian (tools/setup.sh installs them).
find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio video highgui)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(ZLIB REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(tomlplusplus REQUIRED)

# LibTorch's CMake config adds its flags to CMAKE_CXX_FLAGS; keep warnings ours.
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

if(VMPC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()

# vmpc_library(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One library = one concept: headers in include/vmpc/<name>/, sources in src/,
# alias vmpc::<name>.
function(vmpc_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(vmpc_${name} STATIC ${ARG_SOURCES})
  add_library(vmpc::${name} ALIAS vmpc_${name})
  target_include_directories(vmpc_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(vmpc_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(vmpc_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# vmpc_test(NAME SOURCES ... DEPS ...): one GoogleTest binary per library, one
# ctest test per suite of it (tools/cmake/gtest_suites.cmake lists them when
# the binary links).
function(vmpc_test name)
  if(NOT VMPC_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name}_test ${ARG_SOURCES})
  target_link_libraries(${name}_test PRIVATE ${ARG_DEPS} vmpc::testing GTest::gtest)
  set_target_properties(${name}_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set(suites_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_test_suites.cmake)
  add_custom_command(TARGET ${name}_test POST_BUILD
    COMMAND ${CMAKE_COMMAND} -D TEST_EXECUTABLE=$<TARGET_FILE:${name}_test> -D CTEST_FILE=${suites_file}
            -D WORKING_DIR=${CMAKE_SOURCE_DIR} -D SOURCE_DIR=${CMAKE_SOURCE_DIR}
            -P ${PROJECT_SOURCE_DIR}/tools/cmake/gtest_suites.cmake
    BYPRODUCTS ${suites_file}
    VERBATIM)
  set(include_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_test_include.cmake)
  file(WRITE ${include_file}
    "if(EXISTS \"${suites_file}\")\n  include(\"${suites_file}\")\nelse()\n"
    "  add_test(${name}_test_NOT_BUILT ${name}_test_NOT_BUILT)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${include_file})
endfunction()

add_subdirectory(libs)
add_subdirectory(data_collection)
add_subdirectory(training)
add_subdirectory(deploy)
add_subdirectory(apps)
add_subdirectory(tests)
if(VMPC_BUILD_BENCH)
  add_subdirectory(tools/bench)
endif()
