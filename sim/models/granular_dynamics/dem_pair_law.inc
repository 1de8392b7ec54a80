// The DEM pair law over a ContactBatch, for one vector type (included by
// dem_pair_kernel.cc once per instruction set, inside a namespace that
// defines V, the vector of doubles; M, the mask of as many int64_t; and
// SqrtV). Operation for operation as the scalar code (dem.cc: PairForces,
// TangentialForce), so every width gives the scalar loop's bits.
// NOLINT(build/header_guard): included on purpose more than once.

inline V Load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store(double* p, V v) { std::memcpy(p, &v, sizeof v); }

inline void Law(const ContactLaw& p, bool advance, ContactBatch& b) {
  constexpr int kW = sizeof(V) / sizeof(double);
  const M sign = M{} + static_cast<int64_t>(0x8000000000000000ull);
  const V zero = V{};
  for (int k = 0; k < b.padded(); k += kW) {
    const V dx = Load(&b.dx[k]), dz = Load(&b.dz[k]);
    const V dvx = Load(&b.dvx[k]), dvz = Load(&b.dvz[k]);
    const V rs = Load(&b.rs[k]);
    const V dist = SqrtV(Load(&b.r2[k]));
    const V inv = 1.0 / dist;
    const V nx = dx * inv, nz = dz * inv;
    const V v_n = dvx * nx + dvz * nz;
    const V v_t = -dvx * nz + dvz * nx - Load(&b.spin[k]);
    const V f_n = p.k_n * (rs - dist) - p.gamma_n * v_n;
    V zeta = Load(&b.zeta[k]);
    if (advance) zeta += v_t * p.dt;
    // TangentialForce: |F_t| = min(mu |F_n|, |F_s|); on slip the spring is
    // shortened to k_s |zeta| = mu |F_n| (copysign by the sign bit).
    const V f_s = -p.k_s * zeta - p.gamma_s * v_t;
    const V limit = p.mu * (V)((M)f_n & ~sign);
    const V abs_fs = (V)((M)f_s & ~sign);
    const M slip = abs_fs > limit;
    const V magnitude = slip ? limit : abs_fs;
    const V abs_zeta = (V)((M)zeta & ~sign);
    const V shortened = (V)((M)(limit / p.k_s) | ((M)zeta & sign));
    zeta = (slip & (p.k_s * abs_zeta > limit)) ? shortened : zeta;
    const V f_t = zeta > zero ? -magnitude : (zeta < zero ? magnitude : zero);
    Store(&b.zeta[k], zeta);
    Store(&b.ft[k], f_t);
    Store(&b.fx[k], f_n * nx - f_t * nz);
    Store(&b.fz[k], f_n * nz + f_t * nx);
  }
}
