// A MuJoCo engine plugin (passive force): the testbed's compliant object, the 6-DOF linear
// spring-damper between two bodies of `cooperative::held_object::Spring`
// (crates/cooperative/src/held_object.rs), transcribed term by term:
//
//   dp    = p2 - p1 - R1 p_r          dθ    = R1 log(R1ᵀ R2 R_rᵀ)
//   dṗ    = v2 - v1 - ω1 × (R1 p_r)   dθ̇    = ω2 - ω1
//   local = K Raᵀ[dp; dθ] + D Raᵀ[dṗ; dθ̇]   (Ra = R1 R_a,0¹, the rest absolute frame carried by 1)
//   f2 = Ra local_t, m2 = Ra local_r: the wrench end effector 2 exerts on the object (about p2);
//   end effector 1 exerts [-f2; -m2 - (p2 - p1) × f2] (about p1), a massless object.
//
// The object pushes back on each end effector with the opposite wrench, added to qfrc_passive
// with mj_applyFT. The plugin state keeps [f2; m2] of the last evaluation (read, not integrated).
// The end-effector frames T_1, T_2 are two sites (so that the compiler may fuse the ee bodies
// into their parents and the sites still mark the frames).
//
// Config (strings): site1, site2 (site names), stiffness, damping (6 numbers each, translation
// first), rest_pos (3), rest_quat (4, w x y z: frame 2 in frame 1 at rest), abs_quat (4: the rest
// absolute frame in frame 1).
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

typedef struct {
  int s1, s2;
  mjtNum k[6], c[6];
  mjtNum rest_pos[3], rest_quat_inv[4], abs_quat[4];
} Spring;

static const char* kAttributes[] = {"site1",     "site2",    "stiffness", "damping",
                                    "rest_pos",  "rest_quat", "abs_quat"};
#define NATTR ((int)(sizeof(kAttributes) / sizeof(kAttributes[0])))

static int read_numbers(const mjModel* m, int instance, const char* key, mjtNum* out, int n) {
  const char* s = mj_getPluginConfig(m, instance, key);
  if (!s) {
    mju_warning("testbed.spring: missing config '%s'", key);
    return -1;
  }
  char* end = NULL;
  for (int i = 0; i < n; i++) {
    out[i] = strtod(s, &end);
    if (end == s) {
      mju_warning("testbed.spring: config '%s' needs %d numbers", key, n);
      return -1;
    }
    s = end;
  }
  return 0;
}

static int spring_nstate(const mjModel* m, int instance) { return 6; }

static int spring_init(const mjModel* m, mjData* d, int instance) {
  Spring* s = (Spring*)calloc(1, sizeof(Spring));
  if (!s) return -1;
  const char* n1 = mj_getPluginConfig(m, instance, "site1");
  const char* n2 = mj_getPluginConfig(m, instance, "site2");
  s->s1 = n1 ? mj_name2id(m, mjOBJ_SITE, n1) : -1;
  s->s2 = n2 ? mj_name2id(m, mjOBJ_SITE, n2) : -1;
  mjtNum rq[4];
  if (s->s1 < 0 || s->s2 < 0 || read_numbers(m, instance, "stiffness", s->k, 6) ||
      read_numbers(m, instance, "damping", s->c, 6) ||
      read_numbers(m, instance, "rest_pos", s->rest_pos, 3) ||
      read_numbers(m, instance, "rest_quat", rq, 4) ||
      read_numbers(m, instance, "abs_quat", s->abs_quat, 4)) {
    mju_warning("testbed.spring: bad configuration");
    free(s);
    return -1;
  }
  mju_normalize4(rq);
  mju_negQuat(s->rest_quat_inv, rq);
  mju_normalize4(s->abs_quat);
  d->plugin_data[instance] = (uintptr_t)s;
  return 0;
}

static void spring_destroy(mjData* d, int instance) {
  free((void*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

static void spring_copy(mjData* dest, const mjModel* m, const mjData* src, int instance) {
  Spring* s = (Spring*)malloc(sizeof(Spring));
  memcpy(s, (const void*)src->plugin_data[instance], sizeof(Spring));
  dest->plugin_data[instance] = (uintptr_t)s;
}

static void spring_reset(const mjModel* m, mjtNum* state, void* data, int instance) {
  mju_zero(state, 6);
}

static void spring_compute(const mjModel* m, mjData* d, int instance, int capability) {
  if (!(capability & mjPLUGIN_PASSIVE)) return;
  const Spring* s = (const Spring*)d->plugin_data[instance];
  const int s1 = s->s1, s2 = s->s2;
  const int b1 = m->site_bodyid[s1], b2 = m->site_bodyid[s2];
  const mjtNum *p1 = d->site_xpos + 3 * s1, *p2 = d->site_xpos + 3 * s2;
  const mjtNum* R1 = d->site_xmat + 9 * s1;
  mjtNum q1[4], q2[4];
  mju_mat2Quat(q1, R1);
  mju_mat2Quat(q2, d->site_xmat + 9 * s2);

  // deflection, W
  mjtNum arm[3], dp[3], dth[3], qe[4], tmp[4], q1inv[4], rv[3];
  mju_mulMatVec3(arm, R1, s->rest_pos);
  for (int i = 0; i < 3; i++) dp[i] = p2[i] - p1[i] - arm[i];
  mju_negQuat(q1inv, q1);
  mju_mulQuat(tmp, q1inv, q2);
  mju_mulQuat(qe, tmp, s->rest_quat_inv);
  mju_quat2Vel(rv, qe, 1);
  mju_mulMatVec3(dth, R1, rv);

  // deflection rate, W: mj_objectVelocity gives [ω; v] at the site, world axes
  mjtNum v1[6], v2[6], wxa[3], dpd[3], dthd[3];
  mj_objectVelocity(m, d, mjOBJ_SITE, s1, v1, 0);
  mj_objectVelocity(m, d, mjOBJ_SITE, s2, v2, 0);
  mju_cross(wxa, v1, arm);
  for (int i = 0; i < 3; i++) {
    dpd[i] = v2[3 + i] - v1[3 + i] - wxa[i];
    dthd[i] = v2[i] - v1[i];
  }

  // absolute axes Ra = R1 R_a,0¹
  mjtNum qa[4], Ra[9];
  mju_mulQuat(qa, q1, s->abs_quat);
  mju_quat2Mat(Ra, qa);
  mjtNum a[3], b[3], c[3], e[3], lt[3], lr[3];
  mju_mulMatTVec3(a, Ra, dp);
  mju_mulMatTVec3(b, Ra, dth);
  mju_mulMatTVec3(c, Ra, dpd);
  mju_mulMatTVec3(e, Ra, dthd);
  for (int i = 0; i < 3; i++) {
    lt[i] = s->k[i] * a[i] + s->c[i] * c[i];
    lr[i] = s->k[3 + i] * b[i] + s->c[3 + i] * e[i];
  }
  mjtNum f2[3], m2[3];
  mju_mulMatVec3(f2, Ra, lt);
  mju_mulMatVec3(m2, Ra, lr);

  // the object's reaction on each end effector
  mjtNum nf2[3], nm2[3], r[3], rxf[3], m1[3];
  mju_scl3(nf2, f2, -1);
  mju_scl3(nm2, m2, -1);
  mj_applyFT(m, d, nf2, nm2, p2, b2, d->qfrc_passive);
  for (int i = 0; i < 3; i++) r[i] = p2[i] - p1[i];
  mju_cross(rxf, r, f2);
  for (int i = 0; i < 3; i++) m1[i] = m2[i] + rxf[i];
  mj_applyFT(m, d, f2, m1, p1, b1, d->qfrc_passive);

  mjtNum* st = d->plugin_state + m->plugin_stateadr[instance];
  mju_copy3(st, f2);
  mju_copy3(st + 3, m2);
}

mjPLUGIN_LIB_INIT(testbed_spring) {
  mjpPlugin p;
  mjp_defaultPlugin(&p);
  p.name = "testbed.spring";
  p.capabilityflags |= mjPLUGIN_PASSIVE;
  p.nattribute = NATTR;
  p.attributes = kAttributes;
  p.nstate = spring_nstate;
  p.init = spring_init;
  p.destroy = spring_destroy;
  p.copy = spring_copy;
  p.reset = spring_reset;
  p.compute = spring_compute;
  mjp_registerPlugin(&p);
}
