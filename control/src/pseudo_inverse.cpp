#include "pointguard/control/pseudo_inverse.h"

namespace pointguard::control {

// The hands' task (6 rows) and the hands' and gaze task (8 rows) of the whole-body motion.
template class SelectivelyDampedInverse<6>;
template class SelectivelyDampedInverse<8>;

}  // namespace pointguard::control
