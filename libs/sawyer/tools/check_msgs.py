#!/usr/bin/python3
"""Checks vmpc's ROS message definitions before gencpp turns them into headers.

  check_msgs.py MSG_ROOT INTERA_VERSION

* every copied dependency under MSG_ROOT/deps (std_msgs, geometry_msgs,
  sensor_msgs) must have the MD5 of the header Debian installed in
  /usr/include/<pkg>/<Name>.h, or our generated messages would not talk to
  anything else on the ROS graph;
* SolvePositionIK for INTERA_VERSION must have the service MD5 that version of
  Intera serves (SPEC section 2), or every IK call fails on the real robot.
Exit status 1 with a message naming the file on a mismatch.
"""
import os
import re
import sys

import genmsg
import genmsg.msg_loader
import genmsg.gentools

IK_MD5 = {"5.3": "7ae4607244c30c6c631f3693cd280e45", "5.5": "bfaf95727b5cb485d8a6213686b8ea37"}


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


def main():
    root, version = sys.argv[1], sys.argv[2]
    if version not in IK_MD5:
        sys.exit(f"check_msgs: VMPC_INTERA_VERSION must be 5.3 or 5.5, not '{version}'")
    path = search_path(root)
    ctx = genmsg.MsgContext.create_default()
    failures = []
    for pkg in ("std_msgs", "geometry_msgs", "sensor_msgs"):
        d = path[pkg][0]
        for f in sorted(os.listdir(d)):
            name = f[:-4]
            full = f"{pkg}/{name}"
            spec = genmsg.msg_loader.load_msg_from_file(ctx, os.path.join(d, f), full)
            genmsg.msg_loader.load_depends(ctx, spec, path)
            ours = genmsg.compute_md5(ctx, spec)
            theirs = installed_md5(pkg, name)
            if ours != theirs:
                failures.append(f"{os.path.join(d, f)}: MD5 {ours}, the installed /usr/include/{pkg}/{name}.h has {theirs}")
    srv_file = os.path.join(root, "intera_core_msgs", "srv", version, "SolvePositionIK.srv")
    srv = genmsg.msg_loader.load_srv_from_file(ctx, srv_file, "intera_core_msgs/SolvePositionIK")
    genmsg.msg_loader.load_depends(ctx, srv, path)
    md5 = genmsg.compute_md5(ctx, srv)
    if md5 != IK_MD5[version]:
        failures.append(f"{srv_file}: service MD5 {md5}, Intera {version} serves {IK_MD5[version]}")
    if failures:
        sys.exit("check_msgs: message definitions do not match:\n  " + "\n  ".join(failures))
    print(f"check_msgs: dependencies match the installed headers; SolvePositionIK = Intera {version} ({md5})")


if __name__ == "__main__":
    main()
