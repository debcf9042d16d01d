#include <grasp/pipeline/pipeline.h>
