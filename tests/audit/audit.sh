#!/usr/bin/env bash
# Symbol audit of a compiled static library (docs/architecture.md, "How the rules are enforced").
#
#   audit.sh NM LIBRARY
#       Lists every symbol LIBRARY's objects reference (nm: undefined, strong or weak) and fails
#       (exit 1) if any is forbidden in the core: heap (malloc family, operator new/delete in all
#       sized/aligned/nothrow variants, sbrk), exceptions and RTTI (__cxa_throw,
#       __cxa_allocate_exception, __cxa_begin_catch, personality/unwinder, std::__throw_*, typeinfo),
#       stdio and iostreams (printf family, puts, fopen, fwrite, ..., std::cout), files and sockets
#       (open, read, write, socket, send, recv, ...), clocks, threads, the environment and process
#       exit. Exit 0: clean. Exit 2: the library is missing or has no code (the audit proves nothing).
#
#   audit.sh --expect-violation SYM[,SYM...] NM LIBRARY
#       The inverted check: passes only if the audit FAILS on LIBRARY and reports each listed
#       symbol. Used on a deliberately bad translation unit to show the audit catches violations.
#
#   audit.sh --image NM IMAGE.elf
#       The same categories on a fully linked board image: fails if the image defines or references
#       any such symbol (i.e. newlib's malloc, stdio, syscalls or libsupc++'s exception code were linked).
#
# NM is nm for host builds and arm-none-eabi-nm for the board build (CMAKE_NM).
set -uo pipefail

expect=""
image=0
if [ "${1:-}" = "--image" ]; then
  image=1
  shift
elif [ "${1:-}" = "--expect-violation" ]; then
  expect="$2"
  shift 2
fi
if [ $# -ne 2 ]; then
  echo "usage: $0 [--image | --expect-violation SYM,...] NM LIBRARY" >&2
  exit 2
fi
nm_tool="$1"
lib="$2"

if [ ! -s "$lib" ]; then
  echo "audit: FAIL: no library at $lib" >&2
  exit 2
fi
if ! defined=$("$nm_tool" -P --defined-only "$lib" 2>&1); then
  echo "audit: FAIL: $nm_tool could not read $lib: $defined" >&2
  exit 2
fi
n_code=$(awk '$2 ~ /^[TtWw]$/' <<<"$defined" | wc -l)
if [ "$n_code" -eq 0 ]; then
  echo "audit: FAIL: $lib defines no code symbols; nothing was audited" >&2
  exit 2
fi

# Forbidden references, one extended regex per category (matched against the mangled name).
categories=(
  "heap|^(malloc|calloc|realloc|reallocarray|free|cfree|aligned_alloc|posix_memalign|memalign|valloc|pvalloc|malloc_usable_size|_?sbrk|brk|_(malloc|calloc|realloc|free|memalign)_r|__libc_malloc|__libc_free)$"
  "heap (operator new/delete)|^_Z(nw|na|dl|da)"
  "exceptions|^(__cxa_(throw|rethrow|allocate_exception|free_exception|begin_catch|end_catch|get_exception_ptr|current_exception_type|call_unexpected|bad_cast|bad_typeid)|__gxx_personality_(v0|sj0)|_Unwind_(Resume|RaiseException|Resume_or_Rethrow|DeleteException)|__dynamic_cast)$"
  "exceptions (std::__throw_*)|^_ZSt[0-9]+__throw_"
  "rtti|^_ZT[IS]"
  "stdio|^(printf|fprintf|sprintf|snprintf|vprintf|vfprintf|vsprintf|vsnprintf|dprintf|vdprintf|asprintf|vasprintf|iprintf|fiprintf|siprintf|sniprintf|__(v?f?s?n?printf)_chk|scanf|fscanf|sscanf|vscanf|vfscanf|vsscanf|__isoc99_[a-z]*scanf|puts|fputs|putchar|putchar_unlocked|fputc|putc|_IO_putc|fwrite|fwrite_unlocked|fread|fopen|fopen64|freopen|fdopen|fclose|fflush|fseek|fseeko|ftell|ftello|rewind|fgets|fgetc|getc|getchar|gets|ungetc|perror|setvbuf|setbuf|tmpfile|remove|rename|stdin|stdout|stderr|_(v?f?s?n?i?printf|puts|fputs|fputc|putchar|fwrite|fopen|fclose|fflush)_r)$"
  "iostream|^(_ZSt(4cout|4cerr|4clog|3cin|5wcout|5wcerr)|_ZNSo.*|_ZNSi.*|_ZNSt8ios_base4Init.*|_ZSt16__ostream_insert.*|_ZNSt14basic_ofstream.*|_ZNSt14basic_ifstream.*)$"
  "files|^_?(open|open64|openat|creat|close|read|write|pread|pread64|pwrite|pwrite64|readv|writev|lseek|lseek64|fstat|fstat64|stat|stat64|lstat|unlink|mkdir|rmdir|ioctl|fcntl|mmap|mmap64|munmap|dup|dup2|pipe|fsync|isatty|(open|read|write|close|lseek|fstat|isatty)_r)$"
  "sockets|^(socket|socketpair|bind|listen|accept|accept4|connect|send|sendto|sendmsg|recv|recvfrom|recvmsg|setsockopt|getsockopt|shutdown|select|pselect|poll|ppoll|epoll_create|epoll_create1|epoll_ctl|epoll_wait|getaddrinfo|freeaddrinfo|gethostbyname|inet_pton|inet_ntop)$"
  "clocks|^_?(time|clock|clock_gettime|gettimeofday|nanosleep|usleep|sleep|times)$"
  "threads|^(pthread_[a-z_]*|sem_[a-z_]*|__cxa_guard_(acquire|release|abort))$"
  "process/environment|^_?(exit|_exit|_Exit|abort|getenv|setenv|system|fork|execve|kill|raise|signal|atexit)$"
)

if [ $image -eq 1 ]; then
  # Every symbol of the linked image, defined or not.
  refs=$("$nm_tool" -A -P "$lib" 2>/dev/null | awk '{ print $1, $2 }')
else
  refs=$("$nm_tool" -A -P -u "$lib" 2>/dev/null | awk '{ sym = $(NF-1); type = $NF; if (NF >= 3) { sym = $2; type = $3 } ; if (type ~ /^[Uwv]$/) print $1, sym }')
fi
n_refs=$(awk '{print $2}' <<<"$refs" | sort -u | grep -c . || true)

demangle() { if command -v c++filt >/dev/null 2>&1; then c++filt "$1"; else echo "$1"; fi; }

found=()
declare -A seen=()
for c in "${categories[@]}"; do
  name="${c%%|*}"
  regex="${c#*|}"
  while read -r object sym; do
    [ -n "${sym:-}" ] || continue
    [ -n "${seen[$sym]:-}" ] || { found+=("$sym"); seen[$sym]=1; }
    echo "audit: forbidden reference in ${object%:}: $sym = $(demangle "$sym")  [$name]"
  done < <(awk -v re="$regex" '$2 ~ re' <<<"$refs")
done

n_found=${#found[@]}
if [ $image -eq 1 ]; then
  echo "audit: image $lib: $n_code code symbols, $n_refs distinct symbols, $n_found forbidden"
else
  echo "audit: $lib: $n_code code symbols, $n_refs distinct external references, $n_found forbidden"
fi

if [ -z "$expect" ]; then
  [ "$n_found" -eq 0 ] && { echo "audit: PASS"; exit 0; }
  echo "audit: FAIL: the library breaks the core rules (docs/architecture.md)"
  exit 1
fi

# Inverted check: the audit must have failed, and for the expected reasons.
ok=1
if [ "$n_found" -eq 0 ]; then
  echo "audit self-check: FAIL: the audit passed a library that breaks the rules"
  ok=0
fi
IFS=',' read -r -a wanted <<<"$expect"
for w in "${wanted[@]}"; do
  hit=0
  for f in "${found[@]}"; do [ "$f" = "$w" ] && hit=1; done
  if [ $hit -eq 1 ]; then
    echo "audit self-check: caught $w = $(demangle "$w") as expected"
  else
    echo "audit self-check: FAIL: expected the audit to report $w"
    ok=0
  fi
done
[ $ok -eq 1 ] && { echo "audit self-check: PASS (the audit fails on the bad library, as it must)"; exit 0; }
exit 1
