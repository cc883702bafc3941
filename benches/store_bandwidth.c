/*
 * Store bandwidth of one core, for the frame's roofline (benches/README.md): fills a buffer of
 * the size of a frame's outputs again and again (memset, i.e. the C library's widest stores, and
 * a plain loop of 32-byte stores the compiler vectorises) and prints the best and median GB/s.
 * The buffer is touched once before timing, as the renderer reuses its buffers.
 *
 *   cc -O2 -mavx2 -o /tmp/store_bandwidth benches/store_bandwidth.c && /tmp/store_bandwidth 15
 *
 * The argument is the buffer in MB (15: a 1080p PNG frame's primitive ids + 8-bit image; 33: with
 * the f32 colour; 60: every float buffer).
 */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    size_t mb = argc > 1 ? (size_t)atol(argv[1]) : 15;
    size_t n = mb << 20;
    enum { RUNS = 41 };
    uint32_t *buf = aligned_alloc(64, n);
    memset(buf, 1, n);
    for (int kind = 0; kind < 2; kind++) {
        double t[RUNS];
        for (int r = 0; r < RUNS; r++) {
            double t0 = now();
            if (kind == 0) {
                memset(buf, r, n);
            } else {
                for (size_t i = 0; i < n / 4; i++) buf[i] = (uint32_t)(i + r);
            }
            t[r] = now() - t0;
            __asm__ volatile("" ::"r"(buf) : "memory");
        }
        qsort(t, RUNS, sizeof t[0], cmp);
        printf("%s %zu MB: best %.1f GB/s, median %.1f GB/s (%.2f ms)\n",
               kind == 0 ? "memset" : "store loop", mb, n / t[0] / 1e9, n / t[RUNS / 2] / 1e9,
               t[RUNS / 2] * 1e3);
    }
    return 0;
}
