// US Standard Atmosphere 1976 troposphere (model.md section 1) against the published
// standard.
//
// Reference values: U.S. Standard Atmosphere, 1976 (NOAA/NASA/USAF), the troposphere
// tabulated by *geopotential* altitude H (the layer-1 base values 288.15 K, 101325 Pa,
// 1.2250 kg/m^3 and the layer-2 base 216.65 K, 22632.1 Pa at H = 11 km). The model's
// formula takes h as geopotential altitude, so those are the comparable numbers. The more
// often quoted table by *geometric* altitude Z differs by up to a few 1e-4 here (e.g.
// rho(Z = 5 km) = 0.73643 against rho(H = 5 km) = 0.73612), which is the model's
// geometric-vs-geopotential approximation, not an error of the code; one test pins that.
//
// Tolerances: the table prints 5-6 significant digits, so each entry is compared to half
// a unit of its last printed digit.
#include "aero/atmosphere.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ttc::aero {
namespace {

struct TableRow {
  double h;            // geopotential altitude, m
  double temperature;  // K
  double pressure;     // Pa, 6 significant digits as printed
  double density;      // kg/m^3, 5 significant digits as printed
  double density_half_unit;
};

// USSA76, geopotential-altitude table, troposphere.
constexpr TableRow kUssa76[] = {
    {0.0, 288.15, 101325.0, 1.2250, 5e-5},     {1000.0, 281.65, 89874.6, 1.1116, 5e-5},
    {2000.0, 275.15, 79495.2, 1.0065, 5e-5},   {3000.0, 268.65, 70108.5, 0.90912, 5e-6},
    {4000.0, 262.15, 61640.2, 0.81913, 5e-6},  {5000.0, 255.65, 54019.9, 0.73612, 5e-6},
    {6000.0, 249.15, 47181.0, 0.65970, 5e-6},  {8000.0, 236.15, 35599.8, 0.52517, 5e-6},
    {10000.0, 223.15, 26436.3, 0.41271, 5e-6}, {11000.0, 216.65, 22632.1, 0.36392, 5e-6},
};

// Besides half a unit of the printed digit, the model's rounded constants (5.25588 for
// g0 M / (R* L) = 5.255876, 287.053 for R* / M = 287.05307) move p and rho by up to
// ~2e-6 relative; 1e-6 more is allowed for double rounding of the table itself.
constexpr double kConstantsRelTol = 3e-6;

TEST(Ussa76TroposphereTest, MatchesPublishedGeopotentialTable) {
  for (const TableRow& row : kUssa76) {
    SCOPED_TRACE(::testing::Message() << "h = " << row.h << " m");
    const AtmosphereState<double> s = Ussa76Troposphere(row.h);
    // T is linear in h with exact table constants.
    EXPECT_NEAR(s.temperature, row.temperature, 1e-9);
    EXPECT_NEAR(s.pressure, row.pressure, 0.05 + kConstantsRelTol * row.pressure);
    EXPECT_NEAR(s.density, row.density,
                row.density_half_unit + kConstantsRelTol * row.density);
    EXPECT_EQ(Ussa76Density(row.h), s.density);
  }
}

TEST(Ussa76TroposphereTest, SeaLevelIsExact) {
  const AtmosphereState<double> s = Ussa76Troposphere(0.0);
  EXPECT_EQ(s.temperature, 288.15);
  EXPECT_EQ(s.pressure, 101325.0);
  // 101325 / (287.053 * 288.15) = 1.224999..., the standard's 1.2250 to 5 digits.
  EXPECT_NEAR(s.density, 1.2250, 5e-5);
}

TEST(Ussa76TroposphereTest, IdealGasLawHolds) {
  for (double h = 0.0; h <= 11000.0; h += 250.0) {
    const AtmosphereState<double> s = Ussa76Troposphere(h);
    EXPECT_NEAR(s.pressure / (s.density * s.temperature), 287.053, 1e-9) << "h = " << h;
  }
}

// The geometric-altitude table sits slightly off the model because the model does not
// convert Z to H = R Z / (R + Z); this pins the size of that approximation so a change
// of altitude convention in the code is noticed.
TEST(Ussa76TroposphereTest, GeometricTableDiffersOnlyByAltitudeConvention) {
  // USSA76 by geometric altitude Z: rho(1 km) = 1.1117, rho(5 km) = 0.73643,
  // rho(10 km) = 0.41351; T(10 km) = 223.252 K.
  EXPECT_NEAR(Ussa76Density(1000.0), 1.1117, 1e-4);
  EXPECT_NEAR(Ussa76Density(5000.0), 0.73643, 5e-4);
  EXPECT_NEAR(Ussa76Density(10000.0), 0.41351, 1e-3);
  // With H from the standard's Earth radius 6356766 m the model lands on the table.
  const double z = 10000.0;
  const double h = 6356766.0 * z / (6356766.0 + z);
  EXPECT_NEAR(Ussa76Density(h), 0.41351, 5e-6);
  EXPECT_NEAR(Ussa76Troposphere(h).temperature, 223.252, 5e-4);
}

TEST(Ussa76TroposphereTest, DensityPressureTemperatureDecreaseMonotonically) {
  AtmosphereState<double> previous = Ussa76Troposphere(0.0);
  for (double h = 10.0; h <= 11000.0; h += 10.0) {
    const AtmosphereState<double> s = Ussa76Troposphere(h);
    ASSERT_LT(s.density, previous.density) << "h = " << h;
    ASSERT_LT(s.pressure, previous.pressure) << "h = " << h;
    ASSERT_LT(s.temperature, previous.temperature) << "h = " << h;
    previous = s;
  }
}

TEST(Ussa76TroposphereTest, SpeedOfSound) {
  // USSA76: a0 = 340.294 m/s; 295.070 m/s at the tropopause.
  EXPECT_NEAR(Ussa76SpeedOfSound(0.0), 340.294, 5e-4);
  EXPECT_NEAR(Ussa76SpeedOfSound(11000.0), 295.070, 5e-4);
  // The commonly quoted 340.29 m/s to the digits given.
  EXPECT_NEAR(Ussa76SpeedOfSound(0.0), 340.29, 5e-3);
}

}  // namespace
}  // namespace ttc::aero
