#pragma once
// The one place where user units (um, min, pN, J*m, cm^-2) become SI.
// Everything inside the core is SI: metres, seconds, newtons.
namespace myxo::units {
inline constexpr double um = 1e-6;         // micrometre in m
inline constexpr double minute = 60.0;     // minute in s
inline constexpr double hour = 3600.0;     // hour in s
inline constexpr double pN = 1e-12;        // piconewton in N
inline constexpr double um_per_min = um / minute;  // in m/s
inline constexpr double per_cm2 = 1e4;     // cm^-2 in m^-2
inline constexpr double degree = 3.14159265358979323846 / 180.0;  // degree in rad

inline constexpr double to_um(double m) { return m / um; }
inline constexpr double to_um_per_min(double m_per_s) { return m_per_s / um_per_min; }
inline constexpr double to_min(double s) { return s / minute; }
inline constexpr double to_pN(double N) { return N / pN; }
inline constexpr double to_per_cm2(double per_m2) { return per_m2 / per_cm2; }
inline constexpr double to_degree(double rad) { return rad / degree; }
}  // namespace myxo::units
