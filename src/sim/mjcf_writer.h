#pragma once
// Internal: small helpers to write MJCF text (not installed).

#include <Eigen/Geometry>
#include <cstdio>
#include <sstream>
#include <string>

namespace graspkit::sim::internal {

inline std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v == 0.0 ? 0.0 : v);  // no "-0"
  return buf;
}

inline std::string Vec(const Eigen::Vector3d& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }

inline std::string Quat(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return Num(q.w()) + " " + Num(q.x()) + " " + Num(q.y()) + " " + Num(q.z());
}

template <size_t N>
std::string Rgba(const std::array<double, N>& c) {
  std::string s;
  for (size_t i = 0; i < N; ++i) s += (i ? " " : "") + Num(c[i]);
  return s;
}

// Escapes the five XML special characters (paths in attributes).
inline std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace graspkit::sim::internal
