# SPDX-License-Identifier: Apache-2.0
# out: the outputs of the box: the display protocol (proto*.c: encoder, portable decoder), the OSC
# encoder and the VMC/iFacialMocap messages, and the output thread (out.c) over the devices of
# drivers/out (module outdrv). Programs and tests that link the appliance (module app) get both.
MODULES += out
out_SRCS := src/out/proto_cobs.c src/out/proto_enc.c src/out/proto_dec.c src/out/proto_names.c src/out/osc.c src/out/vmc.c \
            src/out/out.c src/out/out_cfg.c
out_DEPS := outdrv runner faces core
