// Deliberately uses the heap: the no-heap symbol check must reject this ELF (WILL_FAIL test).
#include <cstdlib>

int main() {
  void* volatile block = std::malloc(16);
  std::free(block);
  return 0;
}
