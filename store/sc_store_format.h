/* sc_store_format.h -- the byte layout of a store (docs/store-format.md)
 * and the little codecs it is made of.  Every multi-byte field is
 * little-endian whatever the host; fields are written and read one by one,
 * never by casting structs. */
#ifndef SC_STORE_FORMAT_H
#define SC_STORE_FORMAT_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "sc_internal.h" /* sc__mix64 */

#define SC_STORE_MAGIC "SPLCSTOR"
#define SC_STORE_VERSION 2u /* the newest this library reads */
#define SC_SCENE_STORE_MAGIC "SPLCSCNS" /* a scene's stores in one file */
#define SC_PART_MAGIC "SPLCPART"        /* one shard's pages (a store's part) */
#define SC_MANIFEST_MAGIC "SPLCMANI"    /* a store as a list of its parts */
#define SC_STORE_BOM 0x0A0B0C0Du      /* reads back differently if swapped */
#define SC_STORE_HEADER_BYTES 1024u   /* CRC32C in the last 4 bytes */
#define SC_STORE_INDEX_ENTRY 32u      /* offset, size, crc, entries, delta */
#define SC_STORE_PAGE_MAGIC 0x47504353u /* "SCPG" */
#define SC_STORE_PAGE_HEAD 24u        /* magic, page id, ncoef, pad, delta */

/* Field offsets inside the header. */
enum {
    SH_MAGIC = 0, SH_VERSION = 8, SH_BOM = 12, SH_HEADER_BYTES = 16, SH_FLAGS = 20,
    SH_DIMS = 24, SH_ORDERS = 36, SH_DOMAIN = 48, SH_BITS = 52, SH_BOUND = 56,
    SH_BRICK = 60, SH_SEED = 72, SH_PLACEMENT = 80, SH_PROJECTION = 176,
    SH_WIDTH = 180, SH_HEIGHT = 184, SH_CAMERA = 192 /* 18 doubles */,
    SH_EDIT_LO = 336, SH_EDIT_HI = 348, SH_PAGES = 360, SH_PAGE_COUNT = 376,
    SH_INDEX_OFFSET = 384, SH_BASE_OFFSET = 392, SH_FILE_BYTES = 400,
    SH_ENTRIES = 408, SH_COEFFICIENTS = 416, SH_PAPER_BOUND = 424,
    SH_MAX_WEIGHT = 432, SH_BAKED_CRC = 440, SH_HIST = 448 /* 32 u64 */,
    SH_WEIGHT_BYTES = 704, SH_INDEX_BYTES = 712, SH_TABLE_OFFSET = 720,
    SH_TABLE_BYTES = 728, SH_END = 736,
    /* a part's header only (zero in a store's) */
    SH_PART_INDEX = 736, SH_PART_COUNT = 740, SH_PART_FIRST = 744, SH_PART_PAGES = 752,
    SH_PART_BYTES = 760,
    SH_CRC = SC_STORE_HEADER_BYTES - 4
};
enum { SC_STORE_FLAG_BASE = 1u, SC_STORE_FLAG_TABLE = 2u };
/* Version 2: a table store (flag TABLE; page stores are still version 1,
 * so that older readers keep reading them). */
#define SC_STORE_VERSION_PAGES 1u
#define SC_STORE_VERSION_TABLE 2u

static inline void sc__put_u32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}
static inline void sc__put_u64(unsigned char *p, uint64_t v)
{
    for (int i = 0; i < 8; i++)
        p[i] = (unsigned char)(v >> (8 * i));
}
static inline void sc__put_f64(unsigned char *p, double d)
{
    uint64_t v;
    memcpy(&v, &d, 8);
    sc__put_u64(p, v);
}
static inline uint32_t sc__get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
           (uint32_t)p[3] << 24;
}
static inline uint64_t sc__get_u64(const unsigned char *p)
{
    return (uint64_t)sc__get_u32(p) | (uint64_t)sc__get_u32(p + 4) << 32;
}
static inline double sc__get_f64(const unsigned char *p)
{
    uint64_t v = sc__get_u64(p);
    double d;
    memcpy(&d, &v, 8);
    return d;
}

/* LEB128 unsigned varints; zigzag for signed deltas. */
static inline unsigned char *sc__put_varint(unsigned char *p, uint64_t v)
{
    while (v >= 0x80) {
        *p++ = (unsigned char)(v | 0x80);
        v >>= 7;
    }
    *p++ = (unsigned char)v;
    return p;
}
/* Reads one varint from [*p, end); 0 if it runs off the end or past 35
 * bits (nothing in a store is larger). */
static inline int sc__get_varint(const unsigned char **p, const unsigned char *end,
                                 uint64_t *v)
{
    uint64_t r = 0;
    for (int sh = 0; sh < 35; sh += 7) {
        if (*p >= end)
            return 0;
        unsigned char b = *(*p)++;
        r |= (uint64_t)(b & 0x7f) << sh;
        if (!(b & 0x80)) {
            *v = r;
            return 1;
        }
    }
    return 0;
}
static inline uint64_t sc__zigzag(int64_t v)
{
    return ((uint64_t)v << 1) ^ (uint64_t)(v >> 63);
}
static inline int64_t sc__unzigzag(uint64_t v)
{
    return (int64_t)(v >> 1) ^ -(int64_t)(v & 1);
}

/* The dither of docs/store-format.md, Quantization: u in [0, 1) from a counter-based hash of
 * (seed, coefficient, pixel): two rounds of the splitmix64 finaliser
 * (sc__mix64, sc_internal.h). */
static inline double sc__dither(uint64_t seed, uint64_t coef, uint64_t pixel)
{
    uint64_t h = sc__mix64(sc__mix64(seed ^ (coef * 0x9e3779b97f4a7c15ull)) +
                           pixel * 0xc2b2ae3d27d4eb4full);
    return (double)(h >> 11) * (1.0 / 9007199254740992.0);
}

/* CRC32C (Castagnoli), as in iSCSI and ext4; crc32c("123456789") is
 * 0xE3069283.  Hardware instruction when the CPU has it. */
uint32_t sc__crc32c(uint32_t crc, const void *data, size_t n);

#endif
