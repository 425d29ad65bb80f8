#include "core/Result.h"
