# The Sawyer backend (ROS 1, roscpp from Debian); only with -DVMPC_WITH_ROS=ON.
#
# Message headers: the .msg/.srv files under msg/ (Intera and the WSG-50
# driver, written from their field lists; copies of the std/geometry/sensor
# messages they use) are checked by tools/check_msgs.py (dependency MD5s =
# Debian's headers, SolvePositionIK MD5 = the chosen Intera version) and
# turned into C++ headers by Debian's gencpp at build time.
set(VMPC_INTERA_VERSION "5.3" CACHE STRING "Intera version of the robot: 5.3 (also 5.2) or 5.5 (IK service checksums differ)")
set_property(CACHE VMPC_INTERA_VERSION PROPERTY STRINGS 5.3 5.5)
if(NOT VMPC_INTERA_VERSION MATCHES "^5\\.[35]$")
  message(FATAL_ERROR "VMPC_INTERA_VERSION must be 5.3 or 5.5, not '${VMPC_INTERA_VERSION}'")
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(ROSCPP REQUIRED IMPORTED_TARGET roscpp)
find_program(VMPC_ROS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT EXISTS /usr/lib/gencpp/gen_cpp.py)
  message(FATAL_ERROR "VMPC_WITH_ROS=ON needs Debian's gencpp (/usr/lib/gencpp/gen_cpp.py): "
                      "VMPC_WITH_ROS=ON tools/setup.sh installs python3-gencpp and the ROS packages")
endif()

set(msg_root ${CMAKE_CURRENT_SOURCE_DIR}/msg)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(include_flags
  -I intera_core_msgs:${msg_root}/intera_core_msgs/msg
  -I wsg_50_common:${msg_root}/wsg_50_common/msg
  -I std_msgs:${msg_root}/deps/std_msgs/msg
  -I geometry_msgs:${msg_root}/deps/geometry_msgs/msg
  -I sensor_msgs:${msg_root}/deps/sensor_msgs/msg)
file(GLOB_RECURSE msg_deps CONFIGURE_DEPENDS ${msg_root}/*.msg ${msg_root}/*.srv)

add_custom_command(OUTPUT ${gen_dir}/check.stamp
  COMMAND ${VMPC_ROS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_msgs.py ${msg_root} ${VMPC_INTERA_VERSION}
  COMMAND ${CMAKE_COMMAND} -E touch ${gen_dir}/check.stamp
  DEPENDS ${msg_deps} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_msgs.py
  COMMENT "Checking the ROS message definitions (Intera ${VMPC_INTERA_VERSION})")
set(gen_headers)
function(vmpc_gencpp package file)
  get_filename_component(name ${file} NAME_WE)
  set(out ${gen_dir}/${package}/${name}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${VMPC_ROS_PYTHON} /usr/lib/gencpp/gen_cpp.py ${file} -p ${package} -o ${gen_dir}/${package}
            -e /usr/share/gencpp ${include_flags}
    DEPENDS ${file} ${gen_dir}/check.stamp ${msg_deps}
    COMMENT "gencpp ${package}/${name}")
  set(gen_headers ${gen_headers} ${out} PARENT_SCOPE)
endfunction()
foreach(m JointCommand EndpointState AssemblyState)
  vmpc_gencpp(intera_core_msgs ${msg_root}/intera_core_msgs/msg/${m}.msg)
endforeach()
vmpc_gencpp(intera_core_msgs ${msg_root}/intera_core_msgs/srv/${VMPC_INTERA_VERSION}/SolvePositionIK.srv)
foreach(m Cmd Status)
  vmpc_gencpp(wsg_50_common ${msg_root}/wsg_50_common/msg/${m}.msg)
endforeach()
add_custom_target(vmpc_sawyer_msgs DEPENDS ${gen_headers})

vmpc_library(sawyer
  SOURCES src/pieces.cc src/sawyer_robot.cc
  PUBLIC_DEPS vmpc::robot
  PRIVATE_DEPS vmpc::core PkgConfig::ROSCPP ${OpenCV_LIBS})
add_dependencies(vmpc_sawyer vmpc_sawyer_msgs)
target_include_directories(vmpc_sawyer PRIVATE ${gen_dir})
target_compile_definitions(vmpc_sawyer PRIVATE VMPC_INTERA_VERSION="${VMPC_INTERA_VERSION}")

# The stand-in for Intera + gripper + cameras (tests, trying vmpc without a robot).
add_executable(fake_sawyer tools/fake_sawyer.cc)
add_dependencies(fake_sawyer vmpc_sawyer_msgs)
target_include_directories(fake_sawyer PRIVATE ${gen_dir})
target_link_libraries(fake_sawyer PRIVATE vmpc::sawyer PkgConfig::ROSCPP)

vmpc_test(sawyer
  SOURCES tests/pieces_test.cc tests/sawyer_robot_test.cc
  DEPS vmpc::sawyer vmpc::core PkgConfig::ROSCPP)
if(TARGET sawyer_test)
  add_dependencies(sawyer_test vmpc_sawyer_msgs fake_sawyer)
  target_include_directories(sawyer_test PRIVATE ${gen_dir})
  target_compile_definitions(sawyer_test PRIVATE VMPC_FAKE_SAWYER="$<TARGET_FILE:fake_sawyer>")
endif()
if(VMPC_BUILD_TESTS)
  add_test(NAME sawyer.check_msgs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_msgs_test.sh)
endif()
