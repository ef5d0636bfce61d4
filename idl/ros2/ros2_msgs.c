/* The generated .c files of idl/ros2/*.idl are compiled into divnav_ros2_msgs through the
 * divnav_ros2_idl interface library; this file only gives the static library a source of its own. */
#include "builtin_interfaces.h"
#include "geometry_msgs.h"
#include "nav_msgs.h"
#include "sensor_msgs.h"
#include "std_msgs.h"
#include "tf2_msgs.h"
#include "visualization_msgs.h"
