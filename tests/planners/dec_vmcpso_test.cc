#include "planners/dec_vmcpso.h"
