#include "planners/clearance.h"
