// QEMU TCG plugin: exact count of executed guest instructions, per region between two marker
// addresses (the entries of hf_marker_begin and hf_marker_end, platform.h), for the target
// reports (docs/targets.md). Works in qemu-system-arm, qemu-arm and qemu-aarch64.
//
// Debian 12's QEMU 7.2 loads plugins but ships no qemu-plugin.h, so the few entry points used
// here are declared by hand from QEMU's plugin API, version 1 (include/qemu/qemu-plugin.h).
//
//   qemu-… -plugin libholdfast_icount.so,begin=0x…,end=0x…,out=<file> …
//   <file>: "total <n>", then one "region <n>" line per begin → end pair, in execution order.
//
// Every instruction gets an inline 64-bit add (no callback); the two marker instructions also
// get a callback that snapshots the counter. Single vCPU.
#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

extern "C" {
// ---- the used subset of the QEMU plugin API (v1), declared by hand ----
using qemu_plugin_id_t = std::uint64_t;
struct qemu_info_t;  // only passed through
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
using qemu_plugin_vcpu_tb_trans_cb_t = void (*)(qemu_plugin_id_t, qemu_plugin_tb*);
using qemu_plugin_vcpu_udata_cb_t = void (*)(unsigned int vcpu_index, void* userdata);
using qemu_plugin_udata_cb_t = void (*)(qemu_plugin_id_t, void* userdata);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t, qemu_plugin_vcpu_tb_trans_cb_t);
std::size_t qemu_plugin_tb_n_insns(const qemu_plugin_tb*);
qemu_plugin_insn* qemu_plugin_tb_get_insn(const qemu_plugin_tb*, std::size_t);
std::uint64_t qemu_plugin_insn_vaddr(const qemu_plugin_insn*);
void qemu_plugin_register_vcpu_insn_exec_inline(qemu_plugin_insn*, qemu_plugin_op, void*, std::uint64_t);
void qemu_plugin_register_vcpu_insn_exec_cb(qemu_plugin_insn*, qemu_plugin_vcpu_udata_cb_t, qemu_plugin_cb_flags,
                                            void*);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t, qemu_plugin_udata_cb_t, void*);

__attribute__((visibility("default"))) extern const int qemu_plugin_version;
__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t, const qemu_info_t*, int argc,
                                                               char** argv);
// ---- end of the API subset ----
const int qemu_plugin_version = 1;
}

namespace {

std::uint64_t executed = 0;  // bumped inline by every executed instruction
std::uint64_t begin_address = 0, end_address = 0;
std::uint64_t region_start = 0;
bool in_region = false;
// Plain arrays, no destructors: QEMU calls the atexit callback after the plugin's static
// destructors have run (they were registered later), so a std::vector would already be gone.
constexpr std::size_t kMaxRegions = 1 << 16;
std::uint64_t regions[kMaxRegions];
std::size_t num_regions = 0;
bool overflow = false;
const char* out_path = nullptr;

void OnBegin(unsigned int, void*) {
  region_start = executed;
  in_region = true;
}

void OnEnd(unsigned int, void*) {
  if (!in_region) return;
  if (num_regions < kMaxRegions) {
    regions[num_regions++] = executed - region_start;
  } else {
    overflow = true;
  }
  in_region = false;
}

void OnTranslate(qemu_plugin_id_t, qemu_plugin_tb* tb) {
  const std::size_t n = qemu_plugin_tb_n_insns(tb);
  for (std::size_t i = 0; i < n; ++i) {
    qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    const std::uint64_t pc = qemu_plugin_insn_vaddr(insn);
    if (pc == begin_address) qemu_plugin_register_vcpu_insn_exec_cb(insn, OnBegin, QEMU_PLUGIN_CB_NO_REGS, nullptr);
    if (pc == end_address) qemu_plugin_register_vcpu_insn_exec_cb(insn, OnEnd, QEMU_PLUGIN_CB_NO_REGS, nullptr);
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &executed, 1);
  }
}

void OnExit(qemu_plugin_id_t, void*) {
  std::FILE* f = out_path ? std::fopen(out_path, "w") : stderr;
  if (!f) return;
  std::fprintf(f, "total %" PRIu64 "\n", executed);
  for (std::size_t i = 0; i < num_regions; ++i) std::fprintf(f, "region %" PRIu64 "\n", regions[i]);
  if (overflow) std::fprintf(f, "overflow more than %zu regions\n", kMaxRegions);
  if (f != stderr) std::fclose(f);
}

}  // namespace

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t*, int argc, char** argv) {
  for (int i = 0; i < argc; ++i) {
    // Thumb symbols have bit 0 set; instruction addresses do not.
    if (!std::strncmp(argv[i], "begin=", 6)) {
      begin_address = std::strtoull(argv[i] + 6, nullptr, 0) & ~std::uint64_t{1};
    } else if (!std::strncmp(argv[i], "end=", 4)) {
      end_address = std::strtoull(argv[i] + 4, nullptr, 0) & ~std::uint64_t{1};
    } else if (!std::strncmp(argv[i], "out=", 4)) {
      out_path = argv[i] + 4;
    } else {
      std::fprintf(stderr, "holdfast_icount: unknown argument %s (begin=, end=, out=)\n", argv[i]);
      return -1;
    }
  }
  if (begin_address == 0 || end_address == 0) {
    std::fprintf(stderr, "holdfast_icount: begin= and end= are required\n");
    return -1;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, OnTranslate);
  qemu_plugin_register_atexit_cb(id, OnExit, nullptr);
  return 0;
}
