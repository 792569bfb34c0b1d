# The Sawyer backend (ROS 1, roscpp from Debian); only with -DVMPC_WITH_ROS=ON.
#
# Message headers: the .msg/.srv files under msg/ (Intera and the WSG-50
# driver, written from their field lists; copies of the std/geometry/sensor
# messages they use) are checked by tools/check_msgs.py (every definition's MD5
# against the one the robot's software uses, listed there with its source) and
# turned into C++ headers by Debian's gencpp at build time.
set(VMPC_INTERA_VERSION "5.3" CACHE STRING
    "Intera version of the robot: 5.2, 5.3 or 5.5 (the robot state message and the IK service differ)")
set_property(CACHE VMPC_INTERA_VERSION PROPERTY STRINGS 5.2 5.3 5.5)
if(NOT VMPC_INTERA_VERSION MATCHES "^5\\.[235]$")
  message(FATAL_ERROR "VMPC_INTERA_VERSION must be 5.2, 5.3 or 5.5, not '${VMPC_INTERA_VERSION}'")
endif()
# /robot/state: AssemblyState up to 5.2, RobotAssemblyState from 5.3; the IK
# service of 5.2 is 5.3's
if(VMPC_INTERA_VERSION STREQUAL "5.2")
  set(intera_state_msg 5.2/AssemblyState)
  set(intera_ik_dir 5.3)
  set(intera_robot_assembly_state 0)
else()
  set(intera_state_msg 5.3/RobotAssemblyState)
  set(intera_ik_dir ${VMPC_INTERA_VERSION})
  set(intera_robot_assembly_state 1)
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
foreach(m JointCommand EndpointState CollisionDetectionState ${intera_state_msg})
  vmpc_gencpp(intera_core_msgs ${msg_root}/intera_core_msgs/msg/${m}.msg)
endforeach()
vmpc_gencpp(intera_core_msgs ${msg_root}/intera_core_msgs/srv/${intera_ik_dir}/SolvePositionIK.srv)
vmpc_gencpp(wsg_50_common ${msg_root}/wsg_50_common/msg/Cmd.msg)
# wsg_50_common/Status exists in two incompatible versions (legacy and
# current, see msg/wsg_50_common/): both are compiled in, each in a C++
# namespace of its own (wsg_50_common_<version>), and sawyer.gripper.driver
# picks one at run time.  The ROS type name stays wsg_50_common/Status.
foreach(v legacy current)
  set(raw ${gen_dir}/raw_${v}/wsg_50_common/Status.h)
  set(out ${gen_dir}/wsg_50_common_${v}/Status.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${VMPC_ROS_PYTHON} /usr/lib/gencpp/gen_cpp.py ${msg_root}/wsg_50_common/${v}/Status.msg -p wsg_50_common
            -o ${gen_dir}/raw_${v}/wsg_50_common -e /usr/share/gencpp ${include_flags}
    COMMAND ${CMAKE_COMMAND} -DIN=${raw} -DOUT=${out} -DVERSION=${v} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/rename_namespace.cmake
    DEPENDS ${msg_root}/wsg_50_common/${v}/Status.msg ${gen_dir}/check.stamp ${CMAKE_CURRENT_SOURCE_DIR}/tools/rename_namespace.cmake
    COMMENT "gencpp wsg_50_common/Status (${v} driver)")
  list(APPEND gen_headers ${out})
endforeach()
add_custom_target(vmpc_sawyer_msgs DEPENDS ${gen_headers})

vmpc_library(sawyer
  SOURCES src/pieces.cc src/sawyer_cameras.cc src/sawyer_gripper.cc src/sawyer_robot.cc
  PUBLIC_DEPS vmpc::robot vmpc::viz
  PRIVATE_DEPS vmpc::core PkgConfig::ROSCPP ${OpenCV_LIBS})
add_dependencies(vmpc_sawyer vmpc_sawyer_msgs)
target_include_directories(vmpc_sawyer PRIVATE ${gen_dir})
set(msg_definitions VMPC_INTERA_VERSION="${VMPC_INTERA_VERSION}"
    VMPC_INTERA_ROBOT_ASSEMBLY_STATE=${intera_robot_assembly_state})
target_compile_definitions(vmpc_sawyer PRIVATE ${msg_definitions})

# The stand-in for Intera + gripper + cameras (tests, trying vmpc without a robot).
add_executable(fake_sawyer tools/fake_sawyer.cc)
add_dependencies(fake_sawyer vmpc_sawyer_msgs)
target_include_directories(fake_sawyer PRIVATE ${gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(fake_sawyer PRIVATE ${msg_definitions})
target_link_libraries(fake_sawyer PRIVATE vmpc::sawyer PkgConfig::ROSCPP)

vmpc_test(sawyer
  SOURCES tests/pieces_test.cc tests/sawyer_robot_test.cc
  DEPS vmpc::sawyer vmpc::core vmpc::config PkgConfig::ROSCPP)
if(TARGET sawyer_test)
  add_dependencies(sawyer_test vmpc_sawyer_msgs fake_sawyer)
  target_include_directories(sawyer_test PRIVATE ${gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_definitions(sawyer_test PRIVATE ${msg_definitions})
  target_compile_definitions(sawyer_test PRIVATE VMPC_FAKE_SAWYER="$<TARGET_FILE:fake_sawyer>")
endif()
if(VMPC_BUILD_TESTS)
  add_test(NAME sawyer.check_msgs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_msgs_test.sh)
endif()
