#include "planners/vmcpso.h"
