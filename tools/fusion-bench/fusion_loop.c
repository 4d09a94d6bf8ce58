// Bench driver for x-io Fusion (imufusion 1.3.3 sdist, its Fusion/ C core, fetched by run.sh). Separate translation
// unit from FusionAhrs.c, as a user's loop would be: one FusionAhrsUpdate + one
// FusionAhrsGetQuaternion per sample, the quaternion written to q_out.
#include "Fusion.h"
#include <stddef.h>

size_t fusion_ahrs_size(void) { return sizeof(FusionAhrs); }

// README "advanced" settings: NWU, gain 0.5, gyroscope range 2000 dps, rejection 10 deg, timeout 5 s.
void fusion_init_advanced(FusionAhrs *ahrs, float sample_rate, float gain) {
    FusionAhrsInitialise(ahrs);
    const FusionAhrsSettings settings = {
        .sampleRate = sample_rate,
        .convention = FusionConventionNwu,
        .gain = gain,
        .gyroscopeRange = 2000.0f,
        .accelerationRejection = 10.0f,
        .magneticRejection = 10.0f,
        .rejectionTimeout = 5.0f,
    };
    FusionAhrsSetSettings(ahrs, &settings);
}

// Library defaults (fusionAhrsDefaultSettings) with gain 0.5 and the trial's rate.
void fusion_init_default(FusionAhrs *ahrs, float sample_rate) {
    FusionAhrsInitialise(ahrs);
    FusionAhrsSettings settings = fusionAhrsDefaultSettings;
    settings.sampleRate = sample_rate;
    settings.gain = 0.5f;
    FusionAhrsSetSettings(ahrs, &settings);
}

// gyr deg/s, acc g, mag any unit; arrays of n*3 floats; q_out n*4 floats (w, x, y, z).
void fusion_run(FusionAhrs *ahrs, const float *gyr, const float *acc, const float *mag, size_t n, float *q_out) {
    for (size_t i = 0; i < n; i++) {
        const FusionVector g = {.axis = {gyr[3 * i], gyr[3 * i + 1], gyr[3 * i + 2]}};
        const FusionVector a = {.axis = {acc[3 * i], acc[3 * i + 1], acc[3 * i + 2]}};
        const FusionVector m = {.axis = {mag[3 * i], mag[3 * i + 1], mag[3 * i + 2]}};
        FusionAhrsUpdate(ahrs, g, a, m);
        const FusionQuaternion q = FusionAhrsGetQuaternion(ahrs);
        q_out[4 * i] = q.element.w;
        q_out[4 * i + 1] = q.element.x;
        q_out[4 * i + 2] = q.element.y;
        q_out[4 * i + 3] = q.element.z;
    }
}
