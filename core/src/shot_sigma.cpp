#include <tnav/core/shot_sigma.hpp>

#include <cmath>

namespace tnav
{

SensorModel sensor_model_for(const ShotSigma& sigma, SensorModel model)
{
  const auto set = [](ErrorSource& source, double value) {
    if (std::isfinite(value))
    {
      source.sigma = value;
    }
  };
  set(model.east, sigma.east);
  set(model.north, sigma.north);
  set(model.up, sigma.up);
  set(model.heading, sigma.heading);
  set(model.pitch, sigma.pitch);
  return model;
}

} // namespace tnav
