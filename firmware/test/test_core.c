/* Host unit test of the firmware's protocol core against docs/PROTOCOL.md's worked examples.
 * `make -C firmware host && firmware/build/test_core`; test/test_firmware_core.py runs it. */
#include <stdio.h>
#include <string.h>

#include "board.h"
#include "crc16.h"
#include "frame.h"
#include "number.h"

static int failures, checks;

#define CHECK(cond, ...)                                                                      \
    do {                                                                                      \
        checks++;                                                                             \
        if (!(cond)) {                                                                        \
            failures++;                                                                       \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                                       \
            printf(__VA_ARGS__);                                                              \
            printf("\n");                                                                     \
        }                                                                                     \
    } while (0)

static uint16_t crc_of(const char *s) { return crc16((const uint8_t *)s, strlen(s)); }

/* Decodes a whole stream; returns the number of frames and keeps the last one's text. */
static int decode(frame_decoder_t *dec, const char *data, size_t len, char *last, size_t cap)
{
    int n = 0;
    frame_t f;
    for (size_t i = 0; i < len; i++) {
        if (frame_decoder_feed(dec, (uint8_t)data[i], &f)) {
            n++;
            snprintf(last, cap, "%u %s %u", f.seq, f.kind, f.nfields);
        }
    }
    return n;
}

static void test_crc(void)
{
    CHECK(crc_of("123456789") == 0x29B1, "check value %04X", crc_of("123456789"));
    CHECK(crc_of("7,INF,250.0") == 0x65BE, "section 2 example %04X", crc_of("7,INF,250.0"));
    CHECK(crc_of("8,OK,VAC,-60.0") == 0x9C5F, "section 13 sent");
    CHECK(crc_of("8,OK,VAC,)60.0") == 0x1559, "section 13 received");
}

/* Every frame of the document's examples, with its seq, kind and field count. */
static const struct {
    const char *line;
    const char *expect;
} WORKED[] = {
    {"$7,INF,250.0*65BE\n", "7 INF 1"},
    {"$1234,TEL,61234,152.3,-45.2,0B,00*6540\n", "1234 TEL 5"},
    {"$42,TEL,5000,,-61.8,0A,00*F998\n", "42 TEL 5"},
    {"$1,OK,ID,octoboard-sim,1.0.0,1,INF+VAC*2544\n", "1 OK 5"},
    {"$99,TEL,991,0.0,0.0,04,00*E889\n", "99 TEL 5"},
    {"$1,ID*922E\n", "1 ID 0"},
    {"$100,TEL,1000,0.0,0.0,0C,00*EED8\n", "100 TEL 5"},
    {"$2,VENT*B90E\n", "2 VENT 0"},
    {"$2,OK,VENT*ADAD\n", "2 OK 1"},
    {"$3,LIM,250,1000,120,500*F155\n", "3 LIM 4"},
    {"$3,OK,LIM,250,1000,120,500*50C2\n", "3 OK 5"},
    {"$4,CLR*9A73\n", "4 CLR 0"},
    {"$4,OK,CLR,00*1992\n", "4 OK 2"},
    {"$5,RATE,100*4054\n", "5 RATE 1"},
    {"$5,OK,RATE,100*A33C\n", "5 OK 2"},
    {"$101,TEL,1008,0.0,0.0,0C,00*FE9E\n", "101 TEL 5"},
    {"$6,HB*90F4\n", "6 HB 0"},
    {"$6,OK,HB*2CDB\n", "6 OK 1"},
    {"$7,OK,INF,250.0*9682\n", "7 OK 2"},
    {"$116,TEL,1159,3.5,0.0,09,00*C4BE\n", "116 TEL 5"},
    {"$8,VAC,-60.0*7F3D\n", "8 VAC 1"},
    {"$131,TEL,1309,127.9,-1.3,0B,00*41C0\n", "131 TEL 5"},
    {"$9,VAC,-60.0*A774\n", "9 VAC 1"},
    {"$9,OK,VAC,-60.0*E73E\n", "9 OK 2"},
    {"$10,INF,320.0*BD0C\n", "10 INF 1"},
    {"$10,ERR,RANGE,INF 320.0 kPa exceeds the hard cap 300 kPa*3DB5\n",
     "10 ERR 2"},
    {"$202,TEL,2019,250.0,-40.9,0B,00*19CA\n", "202 TEL 5"},
    {"$203,TEL,2029,236.7,-34.9,04,02*7AE8\n", "203 TEL 5"},
    {"$11,INF,100.0*CCAE\n", "11 INF 1"},
    {"$11,ERR,FAULT,INF refused: faults WATCHDOG latched*0EBA\n", "11 ERR 2"},
    {"$261,TEL,2608,0.0,0.0,0C,02*D5F9\n", "261 TEL 5"},
    {"$12,CLR*22C6\n", "12 CLR 0"},
    {"$12,OK,CLR,02*C257\n", "12 OK 2"},
    {"$262,TEL,2618,0.0,0.0,0C,00*049A\n", "262 TEL 5"},
};

static void test_worked_examples(void)
{
    for (size_t i = 0; i < sizeof(WORKED) / sizeof(WORKED[0]); i++) {
        frame_decoder_t dec;
        frame_decoder_init(&dec);
        char last[64] = "";
        int n = decode(&dec, WORKED[i].line, strlen(WORKED[i].line), last, sizeof(last));
        CHECK(n == 1 && strcmp(last, WORKED[i].expect) == 0, "%s -> %d frame(s), '%s'",
              WORKED[i].line, n, last);
    }
}

static void test_rejections(void)
{
    frame_decoder_t dec;
    char last[64] = "";
    frame_decoder_init(&dec);
    const char *flipped = "$8,OK,VAC,)60.0*9C5F\n"; /* section 13: a flipped bit */
    CHECK(decode(&dec, flipped, strlen(flipped), last, sizeof(last)) == 0, "flip passed");
    CHECK(dec.stats.rejected_checksum == 1 && dec.stats.rejected_malformed == 0, "flip counted");

    frame_decoder_init(&dec);
    const char cut[] = "\x00\xff$7,INF,2$6,HB*90F4\n"; /* section 13: cut short */
    int n = decode(&dec, cut, sizeof(cut) - 1, last, sizeof(last));
    CHECK(n == 1 && strcmp(last, "6 HB 0") == 0, "cut stream: %d '%s'", n, last);
    CHECK(dec.stats.bytes_skipped == 2 && dec.stats.rejected_malformed == 1,
          "cut stream counts %u skipped %u malformed", dec.stats.bytes_skipped,
          dec.stats.rejected_malformed);

    frame_decoder_init(&dec);
    const char *lower_crlf = "$6,HB*90f4\r\n"; /* receivers accept lower-case hex and CR LF */
    CHECK(decode(&dec, lower_crlf, strlen(lower_crlf), last, sizeof(last)) == 1, "lower/CRLF");

    frame_decoder_init(&dec);
    char longline[200] = "$1,HB,";
    memset(longline + 6, 'x', 130);
    strcpy(longline + 136, "*0000\n$6,HB*90F4\n");
    n = decode(&dec, longline, strlen(longline), last, sizeof(last));
    CHECK(n == 1 && dec.stats.rejected_malformed == 1, "over-long line: %d frames", n);
}

static void test_writer(void)
{
    char buf[FRAME_MAX_LEN + 8];
    frame_writer_t w;
    frame_begin(&w, buf, sizeof(buf), 7, "INF");
    frame_field(&w, "250.0");
    uint8_t len = frame_end(&w);
    CHECK(len == 18 && strcmp(buf, "$7,INF,250.0*65BE\n") == 0, "writer: %s", buf);
}

static void test_numbers(void)
{
    static const struct {
        float v;
        const char *tenths, *g;
    } CASES[] = {
        {250.0f, "250.0", "250"}, {-60.0f, "-60.0", "-60"}, {0.0f, "0.0", "0"},
        {2.5f, "2.5", "2.5"},     {1000.0f, "1000.0", "1000"}, {0.3f, "0.3", "0.3"},
        {-0.04f, "-0.0", "-0.04"}, {123456.0f, "123456.0", "123456"},
        {1234567.0f, "1234567.0", "1.23457e+06"}, {0.0001f, "0.0", "0.0001"},
        {0.00001f, "0.0", "1e-05"},
    };
    for (size_t i = 0; i < sizeof(CASES) / sizeof(CASES[0]); i++) {
        char t[16], g[16];
        format_tenths(t, CASES[i].v);
        format_g(g, CASES[i].v);
        CHECK(strcmp(t, CASES[i].tenths) == 0, "%%.1f of %g: %s", CASES[i].v, t);
        CHECK(strcmp(g, CASES[i].g) == 0, "%%g of %g: %s", CASES[i].v, g);
    }
    static const char *GOOD[] = {"250.0", "-60.0", "+1", "1.", ".5", "1e3", "2.5E-1", "0",
                                 " 1", "1 ", "1_0"};
    static const char *BAD[] = {"", "abc", "1,0", "nan", "inf", "0x10", "1e", "-", ".",
                                "1e999", "1__0", "_1", "1_", "1 0", "- 1"};
    float v;
    for (size_t i = 0; i < sizeof(GOOD) / sizeof(GOOD[0]); i++)
        CHECK(parse_number(GOOD[i], &v) == NUMBER_OK, "refused '%s'", GOOD[i]);
    for (size_t i = 0; i < sizeof(BAD) / sizeof(BAD[0]); i++)
        CHECK(parse_number(BAD[i], &v) != NUMBER_OK, "accepted '%s'", BAD[i]);
}

int main(void)
{
    test_crc();
    test_worked_examples();
    test_rejections();
    test_writer();
    test_numbers();
    printf("%d checks, %d failures\n", checks, failures);
    return failures ? 1 : 0;
}
