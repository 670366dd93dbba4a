#include "experiments/plan_problem.h"
