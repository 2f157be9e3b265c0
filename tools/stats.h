// The statistics of rates over seeds: the Wilson interval, and one-sided tests of a measured
// rate against a bound (exact binomial for shares of episodes, Poisson for counts per distance).
#pragma once

namespace roverloop {

struct Wilson {
  double low, high;
};
// The Wilson score interval of `successes` in `n` (95 % for the default z).
Wilson wilson_interval(int successes, int n, double z = 1.959963984540054);

// P(X <= k) for X ~ Binomial(n, p).
double binomial_cdf(int k, int n, double p);
// P(X <= k) for X ~ Poisson(lambda).
double poisson_cdf(int k, double lambda);

// One-sided p-values: how likely a result this low (at_least) or this high (at_most) is when the
// true rate sits exactly on the bound. A small p-value says the bound is broken.
double p_below_min(int successes, int n, double min_rate);  // H0: rate >= min_rate
double p_above_max(int events, int n, double max_rate);     // H0: rate <= max_rate
// Events over an exposure (e.g. false alarms over distance / 10 m), H0: rate <= max_rate.
double p_count_above_max(int events, double exposure, double max_rate);

// One-sided Fisher exact test of a drop: the probability, with the margins fixed, of `now_k` of
// `now_n` successes or fewer when `base_k` of `base_n` succeeded before and both share a rate.
double p_drop_fisher(int base_k, int base_n, int now_k, int now_n);

// One-sided exact test of a rise of an event rate (e.g. false alarms per distance): with
// `base_k` events over `base_exposure` before and `now_k` over `now_exposure` now, and one rate
// for both, `now_k` given the total is Binomial(base_k + now_k, now / (base + now) exposure);
// returns P(X >= now_k).
double p_rise_poisson(int base_k, double base_exposure, int now_k, double now_exposure);

}  // namespace roverloop
