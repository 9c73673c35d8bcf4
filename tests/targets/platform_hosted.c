/* platform.h for the host and ARM Linux (static, under qemu-arm / qemu-aarch64): POSIX write(2),
 * no stdio buffering to flush. */
#include <string.h>
#include <unistd.h>

#include "platform.h"

volatile int hf_marker_sink;

void hf_write(const char* text) {
  size_t left = strlen(text);
  while (left > 0) {
    const ssize_t n = write(1, text, left);
    if (n <= 0) return;
    text += n;
    left -= (size_t)n;
  }
}

__attribute__((noinline)) void hf_marker_begin(void) { hf_marker_sink = 1; }
__attribute__((noinline)) void hf_marker_end(void) { hf_marker_sink = 2; }

long hf_stack_high_water(void) { return -1; }
void hf_stack_mark(void) {}
long hf_stack_since_mark(void) { return -1; }
