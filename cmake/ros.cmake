# ROS 1 (Debian 12's roscpp, rosbag, cv_bridge, message_filters and the message headers), for the
# visnav_ros node, `visnav run --bag` and `visnav drive --camera bag:FILE`. Optional: built when
# the packages are found (scripts/install-deps installs them, so CI always builds it).
#
# Debian's rosbag.pc requires a pluginlib.pc that Debian does not ship (its pluginlib is the ROS 2
# one), so pkg-config cannot resolve rosbag: the libraries are found one by one instead. And
# rosbag/bag.h includes that pluginlib, whose headers (and those of class_loader, rcpputils,
# rcutils and ament_index_cpp under it) sit one folder deeper, ROS 2 style:
# /usr/include/pluginlib/pluginlib/class_loader.hpp.
option(VISNAV_ROS "Build the ROS 1 node and bag support when ROS is found" ON)
set(VISNAV_HAVE_ROS OFF)
if(VISNAV_ROS)
  find_path(VISNAV_ROS_INCLUDE_DIR ros/ros.h)
  find_path(VISNAV_ROSBAG_INCLUDE_DIR rosbag/bag.h)
  find_path(VISNAV_CV_BRIDGE_INCLUDE_DIR cv_bridge/cv_bridge.h)
  find_path(VISNAV_ROS_MSGS_INCLUDE_DIR sensor_msgs/Image.h)
  set(VISNAV_ROS_NESTED_INCLUDES)
  foreach(pkg pluginlib class_loader rcpputils rcutils ament_index_cpp)
    find_path(VISNAV_ROS_NESTED_${pkg} ${pkg} PATH_SUFFIXES ${pkg} NO_CACHE)
    if(VISNAV_ROS_NESTED_${pkg} AND IS_DIRECTORY ${VISNAV_ROS_NESTED_${pkg}}/${pkg})
      list(APPEND VISNAV_ROS_NESTED_INCLUDES ${VISNAV_ROS_NESTED_${pkg}})
    endif()
  endforeach()
  set(VISNAV_ROS_LIBS)
  set(missing)
  foreach(lib roscpp rosbag rosbag_storage roscpp_serialization rostime cpp_common rosconsole
              xmlrpcpp cv_bridge message_filters console_bridge)
    find_library(VISNAV_ROS_LIB_${lib} ${lib})
    if(VISNAV_ROS_LIB_${lib})
      list(APPEND VISNAV_ROS_LIBS ${VISNAV_ROS_LIB_${lib}})
    else()
      list(APPEND missing ${lib})
    endif()
  endforeach()
  find_package(Boost QUIET COMPONENTS system thread)
  if(VISNAV_ROS_INCLUDE_DIR AND VISNAV_ROSBAG_INCLUDE_DIR AND VISNAV_CV_BRIDGE_INCLUDE_DIR
     AND VISNAV_ROS_MSGS_INCLUDE_DIR AND NOT missing AND Boost_FOUND)
    set(VISNAV_HAVE_ROS ON)
    add_library(visnav_ros_deps INTERFACE)
    target_include_directories(visnav_ros_deps SYSTEM INTERFACE ${VISNAV_ROS_INCLUDE_DIR}
      ${VISNAV_ROSBAG_INCLUDE_DIR} ${VISNAV_CV_BRIDGE_INCLUDE_DIR} ${VISNAV_ROS_MSGS_INCLUDE_DIR}
      ${VISNAV_ROS_NESTED_INCLUDES})
    target_link_libraries(visnav_ros_deps INTERFACE ${VISNAV_ROS_LIBS} Boost::system Boost::thread)
    message(STATUS "visnav: ROS 1 found: building visnav_ros, `visnav run --bag`, bag: sources")
  else()
    message(STATUS "visnav: ROS 1 not found (missing: ${missing}): no visnav_ros node, no bags "
                   "(scripts/install-deps installs it)")
  endif()
endif()
