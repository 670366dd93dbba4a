#include "planners/tracking.h"
