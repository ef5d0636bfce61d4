/* The generated DivNav.c is compiled into divnav_msgs through the divnav_idl interface library; this
 * file only gives the static library a source of its own. */
#include "DivNav.h"
