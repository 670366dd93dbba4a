#include "planners/pso.h"
