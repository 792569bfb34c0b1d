# cmake -DIN=<gencpp header> -DOUT=<header> -DVERSION=<legacy|current> -P rename_namespace.cmake
# Moves a generated wsg_50_common/Status header into namespace
# wsg_50_common_<VERSION> (its ROS type name, "wsg_50_common/Status", stays).
file(READ ${IN} text)
string(TOUPPER ${VERSION} upper)
string(REPLACE "wsg_50_common::" "wsg_50_common_${VERSION}::" text "${text}")
string(REGEX REPLACE "\nnamespace wsg_50_common\n" "\nnamespace wsg_50_common_${VERSION}\n" text "${text}")
string(REPLACE "WSG_50_COMMON_MESSAGE_STATUS_H" "WSG_50_COMMON_${upper}_MESSAGE_STATUS_H" text "${text}")
file(WRITE ${OUT} "${text}")
