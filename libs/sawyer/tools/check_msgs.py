#!/usr/bin/python3
"""Checks vmpc's ROS message definitions before gencpp turns them into headers.

  check_msgs.py MSG_ROOT INTERA_VERSION

roscpp drops a connection whose message MD5 differs from the other side's, so a
definition that is off by one field never talks to the robot, silently.  Hence:

* every copied dependency under MSG_ROOT/deps (std_msgs, geometry_msgs,
  sensor_msgs) must have the MD5 of the header Debian installed in
  /usr/include/<pkg>/<Name>.h;
* every Intera and WSG-50 definition that the chosen INTERA_VERSION builds
  must have the MD5 the robot's software has (EXPECTED below, each with where
  the number comes from).
Exit status 1 with a message naming the file on a mismatch.
"""
import os
import re
import sys

import genmsg
import genmsg.msg_loader
import genmsg.gentools

VERSIONS = ("5.2", "5.3", "5.5")
ALL = VERSIONS

# (file under MSG_ROOT, ROS type, Intera versions that build it, MD5, where the MD5 comes from)
EXPECTED = [
    ("intera_core_msgs/msg/JointCommand.msg", "intera_core_msgs/JointCommand", ALL,
     "c8c85922d297da6209a089a906207e5d",
     "gencpp header of intera_common (collinthornton/SawyerDroneSimulation, "
     "sawyer_ws/devel/include/intera_core_msgs/JointCommand.h)"),
    ("intera_core_msgs/msg/EndpointState.msg", "intera_core_msgs/EndpointState", ALL,
     "ec04f0f9bc02b3e335181c07d68c2c98",
     "gencpp header of intera_common (collinthornton/SawyerDroneSimulation, .../EndpointState.h)"),
    ("intera_core_msgs/msg/CollisionDetectionState.msg", "intera_core_msgs/CollisionDetectionState", ALL,
     "7bde38c182b4d08fdc0635b116f65d04",
     "rosserial ros_lib header of intera_core_msgs/CollisionDetectionState (the same definition and MD5 as "
     "baxter_core_msgs')"),
    ("intera_core_msgs/msg/5.2/AssemblyState.msg", "intera_core_msgs/AssemblyState", ("5.2",),
     "1dd1da5d897074cd1eece6cc0449a2eb",
     "gencpp header of intera_common 5.2 (TrinityPandaLab/OldSawyerRepo, "
     "devel/include/intera_core_msgs/AssemblyState.h)"),
    ("intera_core_msgs/msg/5.3/RobotAssemblyState.msg", "intera_core_msgs/RobotAssemblyState", ("5.3", "5.5"),
     "df79ce5f75a6b23626e9fcdf1cc4d298",
     "gencpp header of intera_common 5.3+ (collinthornton/SawyerDroneSimulation, .../RobotAssemblyState.h)"),
    ("intera_core_msgs/srv/5.3/SolvePositionIK.srv", "intera_core_msgs/SolvePositionIK", ("5.2", "5.3"),
     "7ae4607244c30c6c631f3693cd280e45", "Intera 5.3's IKService (docs/design.md section 2)"),
    ("intera_core_msgs/srv/5.5/SolvePositionIK.srv", "intera_core_msgs/SolvePositionIK", ("5.5",),
     "bfaf95727b5cb485d8a6213686b8ea37", "Intera 5.5's IKService (docs/design.md section 2)"),
    ("wsg_50_common/msg/Cmd.msg", "wsg_50_common/Cmd", ALL,
     "a9d4654d92a2e086717420189f98c76a", "rosserial ros_lib header of wsg_50_common/Cmd"),
    ("wsg_50_common/legacy/Status.msg", "wsg_50_common/Status", ALL,
     "51c764be2e2c02863274a528dd8b3470",
     "rosserial ros_lib header of wsg_50_common/Status (the field list of nalt/wsg50-ros-pkg@96d8969)"),
    ("wsg_50_common/current/Status.msg", "wsg_50_common/Status", ALL,
     "df4c68ea9a7cc24bb5a7c719ff82374e",
     "genmsg on nalt/wsg50-ros-pkg@0c54ffe wsg_50_common/msg/Status.msg (no generated header found to cross-check)"),
]


def search_path(root):
    path = {}
    for pkg in ("std_msgs", "geometry_msgs", "sensor_msgs"):
        path[pkg] = [os.path.join(root, "deps", pkg, "msg")]
    path["intera_core_msgs"] = [os.path.join(root, "intera_core_msgs", "msg")]
    path["wsg_50_common"] = [os.path.join(root, "wsg_50_common", "msg")]
    return path


def installed_md5(pkg, name):
    header = os.path.join("/usr/include", pkg, name + ".h")
    with open(header) as f:
        text = f.read()
    m = re.search(r'struct MD5Sum<[^>]*' + name + r'_<ContainerAllocator> >\s*\{\s*static const char\* value\(\)\s*\{\s*return "([0-9a-f]{32})"', text)
    if not m:
        sys.exit(f"check_msgs: no MD5Sum found in {header}")
    return m.group(1)


def md5_of(ctx, path, root, rel, ros_type):
    full = os.path.join(root, rel)
    if rel.endswith(".srv"):
        spec = genmsg.msg_loader.load_srv_from_file(ctx, full, ros_type)
    else:
        spec = genmsg.msg_loader.load_msg_from_file(ctx, full, ros_type)
    genmsg.msg_loader.load_depends(ctx, spec, path)
    return genmsg.compute_md5(ctx, spec)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: check_msgs.py MSG_ROOT INTERA_VERSION")
    root, version = sys.argv[1], sys.argv[2]
    if version not in VERSIONS:
        sys.exit(f"check_msgs: VMPC_INTERA_VERSION must be 5.2, 5.3 or 5.5, not '{version}'")
    path = search_path(root)
    ctx = genmsg.MsgContext.create_default()
    failures = []
    for pkg in ("std_msgs", "geometry_msgs", "sensor_msgs"):
        d = path[pkg][0]
        for f in sorted(os.listdir(d)):
            name = f[:-4]
            ours = md5_of(ctx, path, d, f, f"{pkg}/{name}")
            theirs = installed_md5(pkg, name)
            if ours != theirs:
                failures.append(f"{os.path.join(d, f)}: MD5 {ours}, the installed /usr/include/{pkg}/{name}.h has {theirs}")
    checked = []
    for rel, ros_type, versions, want, source in EXPECTED:
        if version not in versions:
            continue
        full = os.path.join(root, rel)
        if not os.path.exists(full):
            failures.append(f"{full}: missing ({ros_type} for Intera {version})")
            continue
        got = md5_of(ctx, path, root, rel, ros_type)
        if got != want:
            kind = "service MD5" if rel.endswith(".srv") else "MD5"
            failures.append(f"{full}: {kind} {got}, the robot's {ros_type} has {want} ({source})")
        checked.append(f"{ros_type} = {got}")
    if failures:
        sys.exit("check_msgs: message definitions do not match:\n  " + "\n  ".join(failures))
    print(f"check_msgs: dependencies match the installed headers; Intera {version}: " + ", ".join(checked))


if __name__ == "__main__":
    main()
