/* Gives the static library a source of its own; the generated BoundTest.c comes through
 * divnav_bound_test_idl. */
#include "BoundTest.h"
