#include "tools/stats.h"

#include <algorithm>
#include <cmath>

namespace roverloop {

Wilson wilson_interval(int s, int n, double z) {
  if (n <= 0) return {0, 1};
  const double p = static_cast<double>(s) / n, z2 = z * z;
  const double denom = 1 + z2 / n;
  const double centre = (p + z2 / (2 * n)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double binomial_cdf(int k, int n, double p) {
  if (k < 0) return 0;
  if (k >= n) return 1;
  if (p <= 0) return 1;
  if (p >= 1) return 0;
  // sum of the terms, each from log-gamma (exact enough for n up to millions)
  double sum = 0;
  for (int i = 0; i <= k; ++i)
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) +
                    i * std::log(p) + (n - i) * std::log1p(-p));
  return std::min(1.0, sum);
}

double poisson_cdf(int k, double lambda) {
  if (k < 0) return 0;
  if (lambda <= 0) return 1;
  double sum = 0;
  for (int i = 0; i <= k; ++i)
    sum += std::exp(i * std::log(lambda) - lambda - std::lgamma(i + 1.0));
  return std::min(1.0, sum);
}

double p_below_min(int successes, int n, double min_rate) {
  return binomial_cdf(successes, n, min_rate);
}

double p_above_max(int events, int n, double max_rate) {
  return 1 - binomial_cdf(events - 1, n, max_rate);
}

double p_count_above_max(int events, double exposure, double max_rate) {
  return 1 - poisson_cdf(events - 1, max_rate * exposure);
}

double p_drop_fisher(int base_k, int base_n, int now_k, int now_n) {
  const int K = base_k + now_k, N = base_n + now_n;
  auto lchoose = [](int n, int k) {
    return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0);
  };
  double sum = 0;
  for (int x = std::max(0, K - base_n); x <= std::min(now_k, K); ++x)
    sum += std::exp(lchoose(K, x) + lchoose(N - K, now_n - x) - lchoose(N, now_n));
  return std::min(1.0, sum);
}

double p_rise_poisson(int base_k, double base_exposure, int now_k, double now_exposure) {
  if (now_k <= 0 || base_exposure <= 0 || now_exposure <= 0) return 1.0;
  const double share = now_exposure / (base_exposure + now_exposure);
  return 1 - binomial_cdf(now_k - 1, base_k + now_k, share);
}

}  // namespace roverloop
