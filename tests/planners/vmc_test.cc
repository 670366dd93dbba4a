#include "planners/vmc.h"
