// US Standard Atmosphere 1976, troposphere only (h <= 11 km), model.md section 1.
#ifndef TTC_AERO_ATMOSPHERE_H_
#define TTC_AERO_ATMOSPHERE_H_

#include <cmath>

namespace ttc::aero {

constexpr double kSeaLevelTemperature = 288.15;  // K
constexpr double kSeaLevelPressure = 101325.0;   // Pa
constexpr double kLapseRate = 0.0065;            // K/m
constexpr double kPressureExponent = 5.25588;
constexpr double kGasConstantAir = 287.053;  // J/(kg K)
constexpr double kHeatCapacityRatio = 1.4;
constexpr double kTroposphereTop = 11000.0;  // m

template <typename T>
struct AtmosphereState {
  T temperature;  // K
  T pressure;     // Pa
  T density;      // kg/m^3
};

//   T = 288.15 - 0.0065 h,  p = 101325 (T / 288.15)^5.25588,  rho = p / (287.053 T)
template <typename T>
AtmosphereState<T> Ussa76Troposphere(const T& altitude_m) {
  using std::pow;
  AtmosphereState<T> s;
  s.temperature = kSeaLevelTemperature - kLapseRate * altitude_m;
  s.pressure =
      kSeaLevelPressure * pow(s.temperature / kSeaLevelTemperature, kPressureExponent);
  s.density = s.pressure / (kGasConstantAir * s.temperature);
  return s;
}

template <typename T>
T Ussa76Density(const T& altitude_m) {
  return Ussa76Troposphere(altitude_m).density;
}

// Speed of sound, for reporting Mach only (TM-4302 ignores Mach).
template <typename T>
T Ussa76SpeedOfSound(const T& altitude_m) {
  using std::sqrt;
  return sqrt(kHeatCapacityRatio * kGasConstantAir *
              Ussa76Troposphere(altitude_m).temperature);
}

}  // namespace ttc::aero

#endif  // TTC_AERO_ATMOSPHERE_H_
