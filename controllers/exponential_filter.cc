#include "controllers/exponential_filter.h"

namespace sortie::controllers {

template class ExponentialFilter<double>;
template class ExponentialFilter<Eigen::Vector2d>;
template class ExponentialFilter<Eigen::Vector3d>;

}  // namespace sortie::controllers
