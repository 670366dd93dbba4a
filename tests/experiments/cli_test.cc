#include "experiments/cli.h"
