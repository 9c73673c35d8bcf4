/* What the target test images need from the platform: text output, the two region markers of the
 * instruction-count plugin (icount_plugin.cpp) and the stack high-water mark. Implemented by
 * startup_cortex_m.c (bare metal, semihosting) and platform_hosted.c (host and Linux).
 * No heap, no stdio on bare metal. */
#ifndef HOLDFAST_TARGETS_PLATFORM_H
#define HOLDFAST_TARGETS_PLATFORM_H

#ifdef __cplusplus
extern "C" {
#endif

/** Writes a NUL-terminated string to the test output (stdout, or the semihosting console). */
void hf_write(const char* text);

/** Region markers: the plugin counts the instructions executed from the entry of
 *  hf_marker_begin to the entry of hf_marker_end. Never inlined; link non-PIE so that the
 *  addresses nm reports are the ones that run. */
void hf_marker_begin(void);
void hf_marker_end(void);

/** Bytes of stack used so far (stack painting), or -1 where it is not measured (hosted). */
long hf_stack_high_water(void);

/** Per-call stack use: hf_stack_mark() notes the stack pointer and paints the free stack below it;
 *  hf_stack_since_mark() returns how many bytes below the mark were written since (-1 hosted). */
void hf_stack_mark(void);
long hf_stack_since_mark(void);

#ifdef __cplusplus
}
#endif

#endif
