#pragma once
// The hand vocabulary of the app. control::Hand is the robot's and the one the app uses (DDS
// samples carry it as their wire value). A targets file names its hands as datasets::Hand,
// which cannot be control's (datasets/ does not see control/); app/ is the one layer that sees
// both, so the conversions live here and nowhere else.
#include <cstddef>

#include "pointguard/control/controller.h"
#include "pointguard/datasets/euroc_dataset.h"

namespace pointguard::app {

inline control::Hand ToControlHand(datasets::Hand hand) {
  return hand == datasets::Hand::kLeft ? control::Hand::kLeft : control::Hand::kRight;
}
inline datasets::Hand ToDatasetsHand(control::Hand hand) {
  return hand == control::Hand::kLeft ? datasets::Hand::kLeft : datasets::Hand::kRight;
}
// control::HandIndex for a control::Hand; a targets file's hand by the same order.
inline std::size_t HandIndex(datasets::Hand hand) { return control::HandIndex(ToControlHand(hand)); }

}  // namespace pointguard::app
