// C wrapper for VQF 2.1.2 (PyPI sdist vqf/cpp). Built twice: double (default) and, with
// -DVQF_SINGLE_PRECISION and renamed classes, float.
#include "vqf.hpp"
#include <cstddef>
#ifdef VQF_SINGLE_PRECISION
#define SFX(n) n##_f32
#else
#define SFX(n) n##_f64
#endif
extern "C" {
void *SFX(vqf_new)(double ts) { return new VQF((vqf_real_t) ts); }
void SFX(vqf_free)(void *p) { delete static_cast<VQF *>(p); }
// one update (9D) + getQuat9D per sample
void SFX(vqf_run)(void *p, const vqf_real_t *gyr, const vqf_real_t *acc, const vqf_real_t *mag, size_t n, vqf_real_t *q_out) {
    VQF *v = static_cast<VQF *>(p);
    for (size_t i = 0; i < n; i++) {
        v->update(gyr + 3 * i, acc + 3 * i, mag + 3 * i);
        v->getQuat9D(q_out + 4 * i);
    }
}
}
