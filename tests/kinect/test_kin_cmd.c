/* SPDX-License-Identifier: Apache-2.0 */
/* test_kin_cmd.c — discovery, command channel (every reply check, retries), the open sequence,
 * registers, motor/LED/accelerometer, over the scripted fake USB backend. */
#include <errno.h>
#include <stdlib.h>

#include "../support/test.h"
#include "core/log.h"
#include "kin_fixture.h"
#include "kinect/kin_priv.h"

static struct kin_dev *dev;

static void open_plain(void)
{
    struct kin_settings s = fx_settings();
    dev = NULL;
    CHECK_EQ_INT(kin_open(NULL, NULL, 0, &s, KIN_MODE_NONE, KIN_MODE_NONE, &fx_arena, &dev), 0);
    if (!dev) SKIP("open failed");
}
static int in_reads_since(int from)
{
    int n = 0;
    for (int i = from; i < fake_log_n; i++) n += fake_log[i].req_type == 0xC0 && fake_log[i].req == 0;
    return n;
}

TEST(discovery_models_siblings_serials)
{
    fake_reset();
    /* two 1414s on bus 1 behind different hubs, each with motor + audio */
    fake_add(0x02ae, 0x010B, 1, 5, 0x0110, 1, "CAM1");
    fake_add(0x02b0, 0x010B, 1, 4, 0x0110, 1, NULL);
    fake_add(0x02ae, 0x010B, 1, 9, 0x0120, 1, "CAM2");
    fake_add(0x02b0, 0x010B, 1, 8, 0x0120, 1, NULL);
    /* a 1473 on bus 2, parent unknown, the only audio device there */
    fake_add(0x02ae, 0x0200, 2, 3, 0, 1, "0000000000000000");
    fake_add(0x02ad, 0x0200, 2, 4, 0, 2, "AUDIO1473");
    /* a K4W on bus 3 whose audio is still in the bootloader */
    fake_add(0x02bf, 0x0100, 3, 2, 0x0301, 1, "0000000000000000");
    fake_add(0x02be, 0x0100, 3, 3, 0x0301, 1, "K4WAUDIO");
    fake_add(0x1d6b, 0x0002, 1, 1, 0, 1, NULL); /* a hub */
    struct kin_desc d[KIN_MAX_DEVICES];
    int n = kin_list(NULL, d, KIN_MAX_DEVICES);
    CHECK_EQ_INT(n, 4);
    CHECK_EQ_INT(d[0].model, KIN_MODEL_1414);
    CHECK(!strcmp(d[0].serial, "CAM1") && !strcmp(d[1].serial, "CAM2"));
    CHECK_EQ_INT(d[0].has_motor, 1);
    CHECK_EQ_INT(d[0].motor.address, 4); /* same parent, not the other one on the bus */
    CHECK_EQ_INT(d[1].motor.address, 8);
    CHECK_EQ_INT(d[2].model, KIN_MODEL_1473);
    CHECK_EQ_INT(d[2].has_motor, 0);
    CHECK_EQ_INT(d[2].has_audio, 1);
    CHECK_EQ_INT(d[2].audio_fw_running, 1);
    CHECK(!strcmp(d[2].serial, "AUDIO1473")); /* from the audio device */
    CHECK_EQ_INT(d[3].model, KIN_MODEL_K4W);
    CHECK_EQ_INT(d[3].audio_fw_running, 0);
    CHECK(!strcmp(d[3].serial, "K4WAUDIO"));
    /* two motors on bus 1 and the camera's parent unknown: no guess */
    struct usb_dev_info l[3] = { { .vid = 0x045e, .pid = 0x02ae, .bcd_device = 0x010B, .bus = 1 },
                                 { .vid = 0x045e, .pid = 0x02b0, .bus = 1, .parent_id = 5 },
                                 { .vid = 0x045e, .pid = 0x02b0, .bus = 1, .parent_id = 6 } };
    CHECK_EQ_INT(kin_list_from(l, 3, d, 4), 1);
    CHECK_EQ_INT(d[0].has_motor, 0);
    /* open by serial picks the second 1414 */
    fx_arena_reset();
    struct kin_settings s = fx_settings();
    s.open_motor = 0;
    struct kin_dev *k = NULL;
    CHECK_EQ_INT(kin_open(NULL, "CAM2", 0, &s, KIN_MODE_NONE, KIN_MODE_NONE, &fx_arena, &k), 0);
    CHECK(k && kin_dev_desc(k)->camera.address == 9);
    kin_close(k);
    CHECK_EQ_INT(kin_open(NULL, "NOPE", 0, &s, KIN_MODE_NONE, KIN_MODE_NONE, &fx_arena, &k), -ENOENT);
    CHECK_EQ_INT(kin_open(NULL, NULL, 7, &s, KIN_MODE_NONE, KIN_MODE_NONE, &fx_arena, &k), -ENOENT);
}

TEST(open_sequence_1414)
{
    fx_1414();
    open_plain();
    CHECK_EQ_INT(fake_cmds_n, 4);
    CHECK_EQ_INT(fake_cmds[0].cmd, 0x16);
    CHECK_EQ_INT(fake_cmds[0].payload[0], 0x41);
    CHECK_EQ_INT(fake_cmds[1].cmd, 0x04);
    CHECK_EQ_INT(fake_cmds[2].cmd, 0x16);
    CHECK_EQ_INT(fake_cmds[2].payload[0], 0x40);
    CHECK_EQ_INT(fake_cmds[3].cmd, 0x16);
    CHECK_EQ_INT(fake_cmds[3].payload[0], 0x00);
    for (int i = 0; i < 4; i++) { CHECK_EQ_INT(fake_cmds[i].tag, i); CHECK_EQ_INT(fake_cmds[i].plen, 10); }
    /* 0x16 payload: param, format 0, resolution 1, 30 fps, offset 0 */
    CHECK(fake_cmds[2].payload[4] == 1 && fake_cmds[2].payload[6] == 30 && fake_cmds[2].payload[8] == 0);
    uint16_t w[8][2];
    CHECK_EQ_INT(fake_reg_writes(w, 8), 0); /* no register is written at open */
    const struct kin_calib *c = kin_calibration(dev);
    CHECK(c != NULL);
    CHECK_EQ_INT(c->const_shift, 200);
    CHECK_EQ_INT(c->fixed_params_len, 322);
    CHECK_EQ_INT(c->zp.ref_pixel_f32, 0x3dd566cf);
    CHECK_EQ_INT(c->zp.emitter_dist_f32, 0x40f00000);
    CHECK_EQ_INT(c->reg.dx_start, 6161);
    CHECK_EQ_INT(c->reg.dydydy_start, 134214659);
    CHECK_EQ_INT(c->reg.ax, 1964);
    CHECK(strstr(fake_ops, "detach:0.0 claim:0.0") != NULL);
    CHECK(strstr(fake_ops, "open:1 claim:1.0") != NULL); /* motor */
    CHECK(strstr(fake_ops, "alt:") == NULL);
    CHECK(!strcmp(kin_dev_desc(dev)->serial, "A00362A08602047A"));
    kin_close(dev);
    CHECK(strstr(fake_ops, "release:0.0 attach:0.0 close:0") != NULL);
}

TEST(open_1473_and_k4w)
{
    fx_1473(1);
    open_plain();
    CHECK_EQ_INT(kin_dev_desc(dev)->model, KIN_MODEL_1473);
    CHECK(!strcmp(kin_dev_desc(dev)->serial, "B44446A11482041B"));
    CHECK_EQ_INT(kin_calibration(dev)->fixed_params_len, 334);
    kin_close(dev);
    fx_1473(1);
    fake_cam.fixed_len = 322; /* a 1414-sized reply from a 1473: refused */
    struct kin_settings s = fx_settings();
    CHECK_EQ_INT(kin_open(NULL, NULL, 0, &s, KIN_MODE_NONE, KIN_MODE_NONE, &fx_arena, &dev), -EPROTO);
    fake_reset();
    fake_cam.fixed_len = 334;
    fake_add(0x02bf, 0x0100, 1, 5, 0x0104, 1, "0000000000000000");
    fake_add(0x02c3, 0x0100, 1, 6, 0x0104, 2, "K4WSERIAL");
    fx_arena_reset();
    open_plain();
    CHECK(strstr(fake_ops, "claim:0.0 alt:0=1") != NULL); /* interface 0, alternate setting 1 */
    CHECK(!strcmp(kin_dev_desc(dev)->serial, "K4WSERIAL"));
    kin_close(dev);
}

TEST(reply_checks)
{
    fx_1414();
    open_plain();
    uint16_t v = 0;
    fake_cam.regs[0x10] = 0x1234;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), 0);
    CHECK_EQ_INT(v, 0x1234);
    CHECK_EQ_INT(dev->cam_tag, 5);
    fake_fault.wrong_tag = 1;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -EPROTO);
    CHECK_EQ_INT(dev->cam_tag, 5); /* not advanced on failure */
    fake_fault.wrong_cmd = 1;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -EPROTO);
    fake_fault.bad_magic = 1;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -EPROTO);
    fake_fault.bad_len = 1;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -EPROTO);
    fake_fault.short_reply = 5; /* shorter than the header */
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -EPROTO);
    fake_fault.short_reply = 10; /* header says 2 words, 2 bytes came */
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -EPROTO);
    CHECK_EQ_INT(fake_cmds[fake_cmds_n - 1].tag, 5);
    v = 0;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), 0);
    CHECK_EQ_INT(v, 0x1234);
    CHECK_EQ_INT(dev->cam_tag, 6);
    uint8_t p[2] = { 0x10, 0 }, r[2];
    CHECK_EQ_INT(kin_cmd(dev, 0x02, p, 2, r, 2), -EMSGSIZE); /* 4-byte reply, room for 2 */
    CHECK_EQ_INT(kin_cmd(dev, 0x02, p, 1, r, 2), -EINVAL);   /* odd payload */
    kin_close(dev); /* (LeakSanitizer: the handles were left open) */
}

TEST(reply_retries)
{
    fx_1414();
    open_plain();
    uint16_t v;
    int from = fake_log_n;
    fake_fault.zero_reads = 3;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), 0);
    CHECK_EQ_INT(in_reads_since(from), 4);
    from = fake_log_n;
    fake_fault.junk512_reads = 2;
    fake_fault.zero_reads = 1;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), 0);
    CHECK_EQ_INT(in_reads_since(from), 4);
    from = fake_log_n;
    dev->set.cmd_read_tries = 50;
    fake_fault.zero_reads = 100;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -ETIMEDOUT);
    CHECK_EQ_INT(in_reads_since(from), 50); /* bounded */
    fake_fault.zero_reads = 0;
    fake_fault.stall_out = 1;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -EPIPE);
    fake_fault.stall_in = 1;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -EPIPE);
    fake_fault.gone = 1;
    CHECK_EQ_INT(kin_read_reg(dev, 0x10, &v), -ENODEV);
    fake_fault.gone = 0;
    kin_close(dev);
}

TEST(registers_and_cmos)
{
    fx_1414();
    open_plain();
    CHECK_EQ_INT(kin_write_reg(dev, 0x105, 0), 0);
    CHECK_EQ_INT(kin_write_reg(dev, 0x15, 33), 0);
    CHECK_EQ_INT(fake_cam.regs[0x15], 33);
    fake_cam.write_status = 1;
    CHECK_EQ_INT(kin_write_reg(dev, 0x15, 34), -EIO);
    fake_cam.write_status = 0;
    uint16_t w[4][2];
    CHECK_EQ_INT(fake_reg_writes(w, 4), 3);
    CHECK(w[0][0] == 0x105 && w[0][1] == 0 && w[1][0] == 0x15 && w[1][1] == 33);
    CHECK_EQ_INT(kin_write_cmos(dev, 0x106, 0x4002), 0);
    CHECK_EQ_INT(fake_cam.cmos[0x106], 0x4002);
    struct fake_cmd *last = &fake_cmds[fake_cmds_n - 1];
    CHECK(last->cmd == 0x95 && last->payload[0] == 1 && last->payload[3] == 0x81); /* bit 15 = write */
    uint16_t v = 0;
    CHECK_EQ_INT(kin_read_cmos(dev, 0x106, &v), 0);
    CHECK_EQ_INT(v, 0x4002);
    kin_close(dev);
}

TEST(motor_1414)
{
    fx_1414();
    open_plain();
    int from = fake_log_n;
    CHECK_EQ_INT(kin_set_led(dev, KIN_LED_GREEN), 0);
    CHECK(fake_log[from].dev_id == 1 && fake_log[from].req_type == 0x40 && fake_log[from].req == 0x06 &&
          fake_log[from].value == 1);
    CHECK_EQ_INT(kin_set_tilt(dev, 40), 0); /* clamped to 31 -> 62 half-degrees */
    CHECK(fake_log[from + 1].req == 0x31 && fake_log[from + 1].value == 62);
    CHECK_EQ_INT(kin_set_tilt(dev, -10), 0);
    CHECK_EQ_INT(fake_log[from + 2].value, 0xFFEC);
    struct kin_motor_state st;
    CHECK_EQ_INT(kin_motor_state(dev, &st), 0);
    CHECK(fake_log[from + 3].req_type == 0xC0 && fake_log[from + 3].req == 0x32 && fake_log[from + 3].len == 10);
    CHECK_EQ_INT(st.accel[0], 16);
    CHECK_EQ_INT(st.accel[1], -819);
    CHECK_EQ_INT(st.accel[2], 32);
    CHECK_EQ_INT(st.tilt_half_deg, -10);
    CHECK_EQ_INT(kin_accel_mm_s2(st.accel[1]), -9806); /* one g */
    kin_close(dev);
}

static void queue_status(uint32_t magic, uint32_t tag, uint32_t status)
{
    uint8_t r[12];
    avb_put_le32(r, magic); avb_put_le32(r + 4, tag); avb_put_le32(r + 8, status);
    fake_bulk_queue(r, 12);
}

TEST(motor_1473_needs_audio_firmware)
{
    fx_1473(1);
    open_plain();
    struct kin_motor_state st;
    CHECK_EQ_INT(kin_set_led(dev, KIN_LED_GREEN), -EOPNOTSUPP);
    CHECK_EQ_INT(kin_motor_state(dev, &st), -EOPNOTSUPP);
    CHECK_EQ_INT(fake_bulk_out_n, 0);
    kin_close(dev);
}

TEST(motor_1473_via_audio_bulk)
{
    fx_1473(2);
    open_plain();
    CHECK(strstr(fake_ops, "open:1 claim:1.0") != NULL);
    queue_status(0x0A6FE000, 0, 0);
    CHECK_EQ_INT(kin_set_led(dev, KIN_LED_RED), 0);
    CHECK_EQ_INT(fake_bulk_out_len[0], 20);
    const uint8_t *o = fake_bulk_out[0];
    CHECK(avb_le32(o) == 0x06022009 && avb_le32(o + 4) == 0 && avb_le32(o + 12) == 0x10 && avb_le32(o + 16) == 4);
    queue_status(0x0A6FE000, 1, 0);
    CHECK_EQ_INT(kin_set_tilt(dev, -20), 0);
    CHECK(avb_le32(fake_bulk_out[1] + 12) == 0x803B && (int32_t)avb_le32(fake_bulk_out[1] + 16) == -20);
    CHECK_EQ_INT(kin_set_tilt(dev, 40), -EINVAL);
    uint8_t state[104] = { 0 };
    avb_put_le32(state + 16, 12); avb_put_le32(state + 20, (uint32_t)-800); avb_put_le32(state + 24, 30); avb_put_le32(state + 28, 5);
    fake_bulk_queue(state, 104);
    queue_status(0x0A6FE000, 2, 0);
    struct kin_motor_state st;
    CHECK_EQ_INT(kin_motor_state(dev, &st), 0);
    CHECK_EQ_INT(fake_bulk_out_len[2], 16);
    CHECK(avb_le32(fake_bulk_out[2] + 8) == 0x68 && avb_le32(fake_bulk_out[2] + 12) == 0x8032);
    CHECK(st.accel[0] == 12 && st.accel[1] == -800 && st.accel[2] == 30 && st.tilt_half_deg == 10);
    queue_status(0x12345678, 3, 0);
    CHECK_EQ_INT(kin_set_led(dev, KIN_LED_OFF), -EPROTO);
    CHECK_EQ_INT(avb_le32(fake_bulk_out[3] + 16), 1); /* off */
    queue_status(0x0A6FE000, 4, 7);
    CHECK_EQ_INT(kin_set_led(dev, KIN_LED_YELLOW), -EIO);
    CHECK_EQ_INT(avb_le32(fake_bulk_out[4] + 16), 3); /* yellow -> green, as libfreenect */
    CHECK_EQ_INT(kin_set_led(dev, KIN_LED_GREEN), -ETIMEDOUT); /* no reply at all */
    kin_close(dev);
}

int main(void)
{
    avb_log_set_level(AVB_LOG_ERROR);
    if (!getenv("TEST_VERBOSE")) avb_log_threshold = -1; /* expected errors: keep the log quiet */
    RUN(discovery_models_siblings_serials);
    RUN(open_sequence_1414);
    RUN(open_1473_and_k4w);
    RUN(reply_checks);
    RUN(reply_retries);
    RUN(registers_and_cmos);
    RUN(motor_1414);
    RUN(motor_1473_needs_audio_firmware);
    RUN(motor_1473_via_audio_bulk);
    return test_summary();
}
