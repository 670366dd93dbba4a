#include "planners/lgl.h"
