/*
 * replay.c: the FLPEC controller from C, over a sample stream; prints the command stream.
 *
 *   replay STREAM.csv --controller iterative|on-demand [--set [controller.]KEY=VALUE]...
 *   replay --udp ADDR:PORT --controller iterative|on-demand [--set ...]
 *
 * The same input and output as `flpec replay` (docs/STREAMS.md): STREAM.csv has the header
 * t_s,pc_pa,pe_pa,pp_pa,ps_pa and one sample per line (an empty field is a missing reading);
 * stdout gets t_s,injector_open,exhaust_open,spark, one line per sample. Settings start at the
 * built-in scenario's (closed-loop, air-supply), as flpec replay's do without --scenario.
 *
 * With --udp the samples come instead from a plant served by `flpec serve` (docs/HIL.md): a
 * hello, then one command datagram answering each sample datagram, until the sample flagged
 * last; a line on stderr says how many were answered. IPv4 ADDR (a dotted quad) only.
 *
 * Build (docs/C-API.md):
 *   cargo build --release -p flpec-control-c
 *   cc -std=c11 -O2 -Icrates/flpec-control-c/include examples/c/replay.c \
 *      target/release/libflpec_control_c.a -lpthread -ldl -lm -o replay
 */
#define _POSIX_C_SOURCE 200809L /* the sockets of --udp under -std=c11 */
#include <errno.h>
#include <math.h>
#include <stdalign.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flpec_control.h"

#if defined(__unix__) || defined(__APPLE__)
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <time.h>
#include <sys/time.h>
#include <unistd.h>
#define HAVE_UDP 1
#endif

/* The shortest decimal that reads back to the same double: its significant digits (no
 * trailing zeros) into digits, and the decimal exponent of the first one into *exp10 (v =
 * d.ddd x 10^exp10). For 1 to 17 digits, printf's correctly rounded nearest decimal is tried,
 * then the decimals one unit above and below it in the last digit: at a power of two the
 * doubles below are twice as dense as those above, and the shortest decimal that reads back
 * can lie above v while the nearest one lies below, outside the interval that reads back to v.
 * This finds what Schubfach (zmij's algorithm) finds: the fewest digits, and of those the
 * decimal nearest v. v is finite and not negative. */
static void shortest(double v, char digits[24], int *exp10) {
  char buf[40], text[48];
  for (int p = 1; p <= 17; p++) {
    snprintf(buf, sizeof buf, "%.*e", p - 1, v);
    unsigned long long m = 0;
    const char *s = buf;
    for (; *s != 'e'; s++)
      if (*s != '.') m = m * 10 + (unsigned long long)(*s - '0');
    int scale = atoi(s + 1) - (p - 1); /* v ~ m x 10^scale */
    const unsigned long long candidates[3] = {m, m + 1, m - 1};
    for (int i = 0; i < 3; i++) {
      unsigned long long c = candidates[i];
      if (c == 0 && v != 0.0) continue;
      snprintf(text, sizeof text, "%llue%d", c, scale);
      if (strtod(text, NULL) != v) continue;
      int n = snprintf(digits, 24, "%llu", c);
      *exp10 = scale + n - 1;
      while (n > 1 && digits[n - 1] == '0') digits[--n] = '\0';
      return;
    }
  }
  /* Not reached: 17 significant digits always read back. */
  snprintf(digits, 24, "0");
  *exp10 = 0;
}

/* Writes v as flpec's streams do: the shortest decimal that reads back to the same double,
 * laid out as Rust's zmij prints it: fixed notation for decimal exponents -5 to 15, with ".0"
 * on whole numbers (0.0, 101325.0, 0.0001), else d.ddde+NN / d.ddde-NN (1e+16, 1.5e-7). A
 * non-finite value is an empty field. */
static void put_number(FILE *out, double v) {
  if (!isfinite(v)) return;
  if (signbit(v)) { fputc('-', out); v = -v; }
  char digits[24];
  int e;
  shortest(v, digits, &e);
  int n = (int)strlen(digits);
  if (e >= -5 && e <= 15) {
    if (e >= 0) {
      if (n <= e + 1) {
        fputs(digits, out);
        for (int i = n; i < e + 1; i++) fputc('0', out);
        fputs(".0", out);
      } else {
        fwrite(digits, 1, (size_t)e + 1, out);
        fputc('.', out);
        fputs(digits + e + 1, out);
      }
    } else {
      fputs("0.", out);
      for (int i = 0; i < -e - 1; i++) fputc('0', out);
      fputs(digits, out);
    }
  } else {
    fputc(digits[0], out);
    if (n > 1) { fputc('.', out); fputs(digits + 1, out); }
    fprintf(out, "e%c%d", e < 0 ? '-' : '+', abs(e));
  }
}

/* One field of a stream line: empty is a missing reading (NaN). 0 on success. */
static int parse_field(const char *text, size_t len, double *v) {
  while (len > 0 && (*text == ' ' || *text == '\t')) { text++; len--; }
  while (len > 0 && (text[len - 1] == ' ' || text[len - 1] == '\t')) len--;
  if (len == 0) { *v = NAN; return 0; }
  char buf[64];
  if (len >= sizeof buf) return -1;
  memcpy(buf, text, len);
  buf[len] = '\0';
  char *end;
  errno = 0;
  *v = strtod(buf, &end);
  return *end == '\0' ? 0 : -1;
}

static int usage(void) {
  fprintf(stderr, "usage: replay (STREAM.csv | --udp ADDR:PORT) --controller iterative|on-demand "
                  "[--set [controller.]KEY=VALUE]...\n");
  return 2;
}

#ifdef HAVE_UDP
/* The link's datagrams (docs/HIL.md): every field little-endian, read and written byte by
 * byte so that the host's byte order does not matter. */
static uint64_t get_le(const unsigned char *b, int n) {
  uint64_t v = 0;
  for (int i = n - 1; i >= 0; i--) v = (v << 8) | b[i];
  return v;
}
static void put_le(unsigned char *b, uint64_t v, int n) {
  for (int i = 0; i < n; i++) { b[i] = (unsigned char)(v & 0xff); v >>= 8; }
}
static double get_f64(const unsigned char *b) {
  uint64_t bits = get_le(b, 8);
  double v;
  memcpy(&v, &bits, sizeof v);
  return v;
}
static void command(unsigned char out[24], uint64_t seq, const flpec_commands *cmd) {
  memset(out, 0, 24);
  put_le(out, 0x43504C46u, 4); /* "FLPC" */
  put_le(out + 4, 1, 2);       /* version */
  put_le(out + 8, seq, 8);
  if (cmd != NULL) {
    out[16] = cmd->injector_open ? 1 : 0;
    out[17] = cmd->exhaust_open ? 1 : 0;
    out[18] = cmd->spark ? 1 : 0;
  }
}

/* Answer the plant at addr ("A.B.C.D:PORT") until its last sample: 0, or 1 on failure. */
static int serve_udp(flpec_controller *c, const char *addr) {
  char host[64];
  const char *colon = strrchr(addr, ':');
  struct sockaddr_in plant = {0};
  plant.sin_family = AF_INET;
  if (colon == NULL || (size_t)(colon - addr) >= sizeof host) goto bad_address;
  memcpy(host, addr, (size_t)(colon - addr));
  host[colon - addr] = '\0';
  long port = strtol(colon + 1, NULL, 10);
  if (port < 1 || port > 65535 || inet_pton(AF_INET, host, &plant.sin_addr) != 1) goto bad_address;
  plant.sin_port = htons((uint16_t)port);
  int fd = socket(AF_INET, SOCK_DGRAM, 0);
  struct timeval wait = {0, 200000}; /* hello again every 200 ms until the first sample */
  if (fd < 0 || connect(fd, (struct sockaddr *)&plant, sizeof plant) != 0 ||
      setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait) != 0) {
    fprintf(stderr, "replay: --udp %s: %s\n", addr, strerror(errno));
    return 1;
  }
  unsigned char in[64], out[24];
  uint64_t answered = 0, last_seq = UINT64_MAX;
  int silent = 0;
  for (;;) {
    if (answered == 0) {
      command(out, UINT64_MAX, NULL); /* hello */
      (void)send(fd, out, sizeof out, 0);
    }
    ssize_t n = recv(fd, in, sizeof in, 0);
    if (n < 0) {
      if (errno == ECONNREFUSED) { /* nobody bound yet: the receive did not wait */
        struct timespec pause = {0, 200000000};
        nanosleep(&pause, NULL);
      }
      if (++silent > 25) { /* 5 s */
        fprintf(stderr, "replay: the plant at %s is silent (answered %llu samples)\n", addr,
                (unsigned long long)answered);
        close(fd);
        return 1;
      }
      continue;
    }
    silent = 0;
    if (n != 56 || get_le(in, 4) != 0x53504C46u || get_le(in + 4, 2) != 1) continue;
    uint64_t seq = get_le(in + 8, 8);
    int last = (int)(get_le(in + 6, 2) & 1);
    if (seq != last_seq) { /* a sample resent while the plant waits is answered as before */
      flpec_sample s = {get_f64(in + 16), get_f64(in + 24), get_f64(in + 32), get_f64(in + 40),
                        get_f64(in + 48)};
      flpec_commands cmd;
      int status = flpec_controller_on_sample(c, &s, &cmd);
      if (status != FLPEC_OK) {
        fprintf(stderr, "replay: sample %llu: %s\n", (unsigned long long)seq,
                flpec_status_message(status));
        close(fd);
        return 1;
      }
      command(out, seq, &cmd);
      last_seq = seq;
      answered++;
    }
    (void)send(fd, out, sizeof out, 0);
    if (last) break;
  }
  close(fd);
  fprintf(stderr, "replay: answered %llu samples from %s\n", (unsigned long long)answered, addr);
  return 0;
bad_address:
  fprintf(stderr, "replay: --udp %s: expected A.B.C.D:PORT\n", addr);
  return 2;
}
#endif

int main(int argc, char **argv) {
  const char *path = NULL, *kind_name = NULL, *udp = NULL;
  const char *sets[64];
  int nsets = 0;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--controller") == 0 && i + 1 < argc) kind_name = argv[++i];
    else if (strcmp(argv[i], "--set") == 0 && i + 1 < argc && nsets < 64) sets[nsets++] = argv[++i];
    else if (strcmp(argv[i], "--udp") == 0 && i + 1 < argc) udp = argv[++i];
    else if (argv[i][0] != '-' && path == NULL) path = argv[i];
    else return usage();
  }
  if ((path == NULL) == (udp == NULL) || kind_name == NULL) return usage();
  flpec_controller_kind kind;
  if (strcmp(kind_name, "iterative") == 0) kind = FLPEC_CONTROLLER_ITERATIVE;
  else if (strcmp(kind_name, "on-demand") == 0) kind = FLPEC_CONTROLLER_ON_DEMAND;
  else return usage();

  /* The controller's storage: a local array, no allocation by the library. */
  alignas(max_align_t) unsigned char storage[4096];
  if (flpec_controller_size() > sizeof storage || flpec_controller_align() > alignof(max_align_t)) {
    fprintf(stderr, "replay: the controller needs %zu bytes aligned to %zu\n",
            flpec_controller_size(), flpec_controller_align());
    return 1;
  }
  flpec_controller *c = flpec_controller_init(storage, sizeof storage, kind);
  if (c == NULL) { fprintf(stderr, "replay: flpec_controller_init failed\n"); return 1; }
  for (int i = 0; i < nsets; i++) {
    char key[128];
    const char *eq = strchr(sets[i], '=');
    const char *name = strncmp(sets[i], "controller.", 11) == 0 ? sets[i] + 11 : sets[i];
    double value;
    if (eq == NULL || eq <= name || (size_t)(eq - name) >= sizeof key ||
        parse_field(eq + 1, strlen(eq + 1), &value) != 0) {
      fprintf(stderr, "replay: --set %s: expected KEY=NUMBER\n", sets[i]);
      return 2;
    }
    memcpy(key, name, (size_t)(eq - name));
    key[eq - name] = '\0';
    int status = flpec_controller_set(c, key, value);
    if (status != FLPEC_OK) {
      fprintf(stderr, "replay: --set %s: %s\n", sets[i], flpec_status_message(status));
      return 2;
    }
  }

  if (udp != NULL) {
#ifdef HAVE_UDP
    return serve_udp(c, udp);
#else
    fprintf(stderr, "replay: --udp needs POSIX sockets\n");
    return 2;
#endif
  }
  FILE *in = fopen(path, "r");
  if (in == NULL) { fprintf(stderr, "replay: %s: %s\n", path, strerror(errno)); return 1; }
  char line[1024];
  long number = 1;
  if (fgets(line, sizeof line, in) != NULL) line[strcspn(line, "\r\n")] = '\0';
  else line[0] = '\0';
  if (strcmp(line, "t_s,pc_pa,pe_pa,pp_pa,ps_pa") != 0) {
    fprintf(stderr, "replay: %s:1: expected the header t_s,pc_pa,pe_pa,pp_pa,ps_pa\n", path);
    return 1;
  }
  static char out_buffer[1 << 16];
  setvbuf(stdout, out_buffer, _IOFBF, sizeof out_buffer);
  puts("t_s,injector_open,exhaust_open,spark");
  while (fgets(line, sizeof line, in) != NULL) {
    number++;
    size_t len = strcspn(line, "\r\n");
    double v[5];
    const char *field = line;
    int k = 0;
    for (;;) {
      size_t flen = strcspn(field, ",\r\n");
      if (k == 5 || parse_field(field, flen, &v[k]) != 0) {
        fprintf(stderr, "replay: %s:%ld: expected 5 numbers or empty fields\n", path, number);
        return 1;
      }
      k++;
      if (field + flen >= line + len) break;
      field += flen + 1;
    }
    if (k != 5) {
      fprintf(stderr, "replay: %s:%ld: %d fields, expected 5\n", path, number, k);
      return 1;
    }
    flpec_sample s = {v[0], v[1], v[2], v[3], v[4]};
    flpec_commands cmd;
    int status = flpec_controller_on_sample(c, &s, &cmd);
    if (status != FLPEC_OK) {
      fprintf(stderr, "replay: %s:%ld: %s\n", path, number, flpec_status_message(status));
      return 1;
    }
    put_number(stdout, s.t_s);
    printf(",%d,%d,%d\n", cmd.injector_open, cmd.exhaust_open, cmd.spark);
  }
  fclose(in);
  return fflush(stdout) == 0 ? 0 : 1;
}
