/*
 * Plain per-contact loop of the LIGGGHTS `rolling_friction epsd3` torque
 * (LIGGGHTS-PUBLIC src/rolling_model_epsd3.h, calcRollTorque; spec section 5.3),
 * for benchmarks/bench_kernel.py only. Not part of the epsd3 package.
 *
 * Memory layout is that of epsd3.laws.rolling.epsd3: vectors are three
 * contiguous component rows of m doubles each (x row, then y, then z), per-contact
 * scalars are arrays of m doubles, `capped` is m bytes (numpy bool).
 * Defaults only: torsionTorque off, history updated.
 *
 * No intrinsics: the compiler may vectorise the loop (cc -O3 -march=native
 * -fno-math-errno lets it use vector sqrt).
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>

void epsd3_loop(ptrdiff_t m,
                const double *restrict w, const double *restrict en,
                const double *restrict hist, const double *restrict kn,
                const double *restrict fn, const double *restrict r,
                const double *restrict ir, const double *restrict rmu,
                const double *restrict eta, double k_fac, double dt,
                double *restrict torque, double *restrict hist_out,
                uint8_t *restrict capped)
{
    const double *restrict wx = w, *restrict wy = w + m, *restrict wz = w + 2 * m;
    const double *restrict ex = en, *restrict ey = en + m, *restrict ez = en + 2 * m;
    const double *restrict hx = hist, *restrict hy = hist + m, *restrict hz = hist + 2 * m;
    double *restrict tx = torque, *restrict ty = torque + m, *restrict tz = torque + 2 * m;
    double *restrict ox = hist_out, *restrict oy = hist_out + m, *restrict oz = hist_out + 2 * m;

    for (ptrdiff_t i = 0; i < m; ++i) {
        /* 1. torsion removal */
        const double dot = wx[i] * ex[i] + wy[i] * ey[i] + wz[i] * ez[i];
        const double wtx = wx[i] - ex[i] * dot;
        const double wty = wy[i] - ey[i] * dot;
        const double wtz = wz[i] - ez[i] * dot;
        /* 2. stiffness, in LIGGGHTS' order of multiplication */
        const double kr = k_fac * kn[i] * rmu[i] * rmu[i] * r[i] * r[i];
        /* 3. trial torque */
        const double f = dt * kr;
        double mx = hx[i] + wtx * f;
        double my = hy[i] + wty * f;
        double mz = hz[i] + wtz * f;
        /* 4.-5. cap (strict test) */
        const double mag = sqrt(mx * mx + my * my + mz * mz);
        const double m_max = fabs(fn[i]) * r[i] * rmu[i];
        const int full = mag > m_max;
        const double scale = full ? m_max / mag : 1.0;
        /* 6. dashpot only below full mobilisation */
        const double c_r = full ? 0.0 : eta[i] * 2.0 * sqrt(ir[i] * kr);
        mx *= scale;
        my *= scale;
        mz *= scale;
        ox[i] = mx;
        oy[i] = my;
        oz[i] = mz;
        tx[i] = mx + c_r * wtx;
        ty[i] = my + c_r * wty;
        tz[i] = mz + c_r * wtz;
        capped[i] = (uint8_t)full;
    }
}

/*
 * Memory-bandwidth floor: the same streams as epsd3_loop (15 doubles read,
 * 6 doubles and 1 byte written per contact, 169 bytes), in one loop like epsd3_loop,
 * with almost no arithmetic.
 * Same signature as epsd3_loop so that the benchmark calls both alike.
 */
void stream_floor(ptrdiff_t m,
                  const double *restrict w, const double *restrict en,
                  const double *restrict hist, const double *restrict kn,
                  const double *restrict fn, const double *restrict r,
                  const double *restrict ir, const double *restrict rmu,
                  const double *restrict eta, double k_fac, double dt,
                  double *restrict torque, double *restrict hist_out,
                  uint8_t *restrict capped)
{
    (void)k_fac;
    (void)dt;
    for (ptrdiff_t i = 0; i < m; ++i) {
        for (ptrdiff_t k = 0; k < 3; ++k) /* unrolled by the compiler */
            torque[k * m + i] = w[k * m + i] + en[k * m + i] + hist[k * m + i];
        hist_out[i] = kn[i] + fn[i];
        hist_out[m + i] = r[i] + ir[i];
        hist_out[2 * m + i] = rmu[i] + eta[i];
        capped[i] = (uint8_t)(kn[i] > r[i]);
    }
}
