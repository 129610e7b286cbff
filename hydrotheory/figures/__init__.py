"""One function per paper figure, each taking data and returning a matplotlib Figure."""
