/* Two controllers in one program are independent: stepped interleaved, each gives what it
 * gives when stepped alone. No global state in the library. Exit 0 and "ok" when they agree. */
#include <math.h>
#include <stdalign.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "flpec_control.h"

#define N 20000

static flpec_sample sample(int k) {
  double t = k * 1e-4;
  double pp = 101325.0 + 6e5 * (0.5 - 0.5 * cos(t * 2.0 * 3.141592653589793 * 20.0));
  flpec_sample s = {t, pp * 1.2, pp * 0.9, (k % 301 == 0) ? NAN : pp, 5.8e5 + (k % 13) * 100.0};
  return s;
}

typedef struct { alignas(max_align_t) unsigned char bytes[4096]; } storage;

static flpec_controller *make(storage *st, flpec_controller_kind kind, double gain) {
  flpec_controller *c = flpec_controller_init(st->bytes, sizeof st->bytes, kind);
  if (c == NULL) return NULL;
  const char *key = kind == FLPEC_CONTROLLER_ITERATIVE ? "small_gain_s_per_pa" : "margin_gain_s_per_pa";
  if (flpec_controller_set(c, key, gain) != FLPEC_OK) return NULL;
  return c;
}

static int same(const flpec_commands *a, const flpec_commands *b) {
  return a->injector_open == b->injector_open && a->exhaust_open == b->exhaust_open &&
         a->spark == b->spark;
}

int main(void) {
  static flpec_commands alone[2][N];
  static storage sa, sb;
  if (flpec_controller_size() > sizeof sa.bytes || flpec_controller_align() > alignof(max_align_t)) {
    puts("storage too small");
    return 1;
  }
  const flpec_controller_kind kinds[2] = {FLPEC_CONTROLLER_ITERATIVE, FLPEC_CONTROLLER_ON_DEMAND};
  const double gains[2] = {3e-8, 2e-7};
  for (int kk = 0; kk < 2; kk++) {
    /* Alone: each of the two settings, one after the other. */
    for (int g = 0; g < 2; g++) {
      flpec_controller *c = make(&sa, kinds[kk], gains[g]);
      if (c == NULL) { puts("init failed"); return 1; }
      for (int k = 0; k < N; k++) {
        flpec_sample s = sample(k);
        if (flpec_controller_on_sample(c, &s, &alone[g][k]) != FLPEC_OK) { puts("step failed"); return 1; }
      }
    }
    /* Together: stepped in turn, and differently configured. */
    flpec_controller *a = make(&sa, kinds[kk], gains[0]);
    flpec_controller *b = make(&sb, kinds[kk], gains[1]);
    if (a == NULL || b == NULL) { puts("init failed"); return 1; }
    int differ = 0;
    for (int k = 0; k < N; k++) {
      flpec_sample s = sample(k);
      flpec_commands ca, cb;
      if (flpec_controller_on_sample(a, &s, &ca) != FLPEC_OK ||
          flpec_controller_on_sample(b, &s, &cb) != FLPEC_OK) { puts("step failed"); return 1; }
      if (!same(&ca, &alone[0][k]) || !same(&cb, &alone[1][k])) {
        printf("kind %d: sample %d differs from the controller stepped alone\n", kk, k);
        return 1;
      }
      differ += !same(&ca, &cb);
    }
    /* The two settings must matter, or the test shows nothing. */
    if (differ == 0) { printf("kind %d: the two gains gave the same commands\n", kk); return 1; }
    printf("kind %d: %d samples differ between the two settings\n", kk, differ);
  }
  puts("ok");
  return 0;
}
