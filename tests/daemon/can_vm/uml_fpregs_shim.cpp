// LD_PRELOAD shim for Debian's user-mode-linux 6.1 (linux.uml) on hosts with AVX-512.
//
// UML saves and restores its processes' FP state with PTRACE_{GET,SET}REGSET(NT_X86_XSTATE)
// into a fixed buffer sized for the x87/SSE/AVX XSAVE layout (struct _xstate).
// The host kernel accepts PTRACE_SETREGSET(NT_X86_XSTATE) only with the whole XSAVE area of
// its CPU (a few KB with AVX-512) and fails with EFAULT, and UML panics at the first
// user-space process: "userspace - ptrace set fp regs failed, errno = 14". UML probes the
// regset once at boot and, when the probe fails, falls back to PTRACE_{GET,SET}FPREGS (the
// 512-byte FXSAVE area: x87 and SSE). This shim makes that probe fail, so UML keeps x87/SSE
// state per process but not the AVX upper halves: the guest's programs must not use AVX,
// hence run_can_vm.sh's guest runs them with glibc's AVX string functions off
// (GLIBC_TUNABLES); licd itself is built for the baseline x86-64 ISA (SSE2).
#include <elf.h>
#include <dlfcn.h>
#include <sys/ptrace.h>
#include <sys/types.h>

#include <cerrno>
#include <cstdarg>

namespace {

using PtraceFn = long (*)(enum __ptrace_request, pid_t, void*, void*);

PtraceFn real_ptrace() {
  static const auto fn = reinterpret_cast<PtraceFn>(::dlsym(RTLD_NEXT, "ptrace"));
  return fn;
}

}  // namespace

// glibc declares ptrace variadic; UML always passes pid, addr and data.
extern "C" long ptrace(enum __ptrace_request request, ...) {
  va_list ap;
  va_start(ap, request);
  const pid_t pid = va_arg(ap, pid_t);
  void* addr = va_arg(ap, void*);
  void* data = va_arg(ap, void*);
  va_end(ap);
  const bool xstate = (request == PTRACE_GETREGSET || request == PTRACE_SETREGSET) &&
                      reinterpret_cast<unsigned long>(addr) == NT_X86_XSTATE;
  if (xstate) {
    errno = EIO;  // as a kernel without the regset answers
    return -1;
  }
  return real_ptrace()(request, pid, addr, data);
}
