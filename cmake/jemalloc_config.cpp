// jemalloc's compiled-in options (read at its start, before MALLOC_CONF, which still overrides
// them): extents and jemalloc's own metadata on transparent huge pages, which this machine
// grants on request (madvise mode). See cmake/Allocator.cmake for why.
extern "C" {
extern const char* malloc_conf;
const char* malloc_conf = "thp:always,metadata_thp:auto";
}
