# SPDX-License-Identifier: Apache-2.0
# pkg: make install / uninstall (PREFIX, DESTDIR) and make deb (a Debian package of the board's
# build with dpkg-deb: avatarbox_VERSION_ARCH.deb). Layout (docs/install.md; core/paths.h finds it):
#   $(PREFIX)/bin/avatarbox                     the board's binary
#   $(PREFIX)/lib/avatarbox/libusb-replay.so    the replay shim (run on a capture, no Kinect)
#   $(PREFIX)/lib/avatarbox/avatarbox-cv.so     the OpenCV plugin of a host build (files, video)
#   $(PREFIX)/share/avatarbox/models/           lm68.bin face_hog.bin face_cascade.bin
#   $(PREFIX)/share/avatarbox/basis/face.avbs   the blendshape basis
#   $(PREFIX)/share/avatarbox/default-capture.pcap   the default scene capture
#   $(PREFIX)/share/doc/avatarbox/              README, deploy.md, protocol.md, install.md, copyright
#   $(SYSCONFDIR)/avatarbox/avatarbox.conf      the settings (kiosk boards: [run] source = kinect,
#                                               realtime = true); kept when it exists
#   udev rules, the gspca blacklist, the usbfs tmpfiles line, the systemd unit (board/common):
#   a package (PREFIX=/usr) puts them under /lib and /usr/lib as Debian does, a local install the
#   rules, blacklist and tmpfiles line under /etc (the administrator's folders); the unit always
#   in /lib/systemd/system, its ExecStart pointing at $(PREFIX)/bin/avatarbox.
# The data comes from the host build ($(HOST_B): run make first), the binary and the shim from
# the board's ($(B)). The version is AVB_VERSION of src/app/cmd_version.c (what `avatarbox version`
# prints). make deb needs dpkg-deb and dpkg-shlibdeps (dpkg-dev); pkg/mkdeb.sh does the package.
PREFIX        ?= /usr/local
BINDIR        ?= $(PREFIX)/bin
AVB_LIBDIR    ?= $(PREFIX)/lib/avatarbox
AVB_DATADIR   ?= $(PREFIX)/share/avatarbox
AVB_DOCDIR    ?= $(PREFIX)/share/doc/avatarbox
AVB_CONFDIR   ?= $(SYSCONFDIR)/avatarbox
SYSTEMDUNITDIR ?= /lib/systemd/system
ifeq ($(PREFIX),/usr)
UDEVRULESDIR  ?= /lib/udev/rules.d
MODPROBEDIR   ?= /lib/modprobe.d
TMPFILESDIR   ?= /usr/lib/tmpfiles.d
else
UDEVRULESDIR  ?= /etc/udev/rules.d
MODPROBEDIR   ?= /etc/modprobe.d
TMPFILESDIR   ?= /etc/tmpfiles.d
endif
INSTALL       ?= install
# the large data files (hundreds of MB): make deb links them into its staging tree instead
INSTALL_BIG   ?= $(INSTALL) -m 0644
AVB_VERSION_STR := $(shell sed -n 's/^\#define AVB_VERSION "\(.*\)"/\1/p' src/app/cmd_version.c)
DEB_COMPRESS  ?= zstd

PKG_MODELS := lm68.bin face_hog.bin face_cascade.bin
PKG_DATA   := $(addprefix $(HOST_B)/models/,$(PKG_MODELS)) $(HOST_B)/basis/face.avbs $(HOST_B)/default-capture.pcap
PKG_RULES  := $(wildcard board/common/5*-avatarbox-*.rules)
PKG_DOCS   := README docs/deploy.md docs/protocol.md docs/install.md

ifeq ($(KIOSK),1)
# a kiosk build does not make the data: it is the host build's
$(PKG_DATA):
	@echo "$@ is made by the host build: run make (BOARD=$(HOST_BOARD)) first" >&2; exit 1
endif

# The host build's OpenCV plugin (src/host/cvload), loaded at the first decode; a kiosk has none.
PKG_CV := $(if $(filter 1,$(KIOSK)),,$(B)/avatarbox-cv.so)

.PHONY: install uninstall deb
install: $(B)/avatarbox $(B)/libusb-replay.so $(PKG_CV) $(PKG_DATA)
	@test -n "$(AVB_VERSION_STR)" || { echo "no AVB_VERSION in src/app/cmd_version.c" >&2; exit 1; }
	$(INSTALL) -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(AVB_LIBDIR) $(DESTDIR)$(AVB_DATADIR)/models \
	    $(DESTDIR)$(AVB_DATADIR)/basis $(DESTDIR)$(AVB_DOCDIR) $(DESTDIR)$(AVB_CONFDIR) \
	    $(DESTDIR)$(UDEVRULESDIR) $(DESTDIR)$(MODPROBEDIR) $(DESTDIR)$(TMPFILESDIR) $(DESTDIR)$(SYSTEMDUNITDIR)
	$(INSTALL) -m 0755 $(B)/avatarbox $(DESTDIR)$(BINDIR)/avatarbox
	$(INSTALL) -m 0644 $(B)/libusb-replay.so $(DESTDIR)$(AVB_LIBDIR)/libusb-replay.so
	$(if $(PKG_CV),$(INSTALL) -m 0644 $(PKG_CV) $(DESTDIR)$(AVB_LIBDIR)/avatarbox-cv.so)
	for m in $(PKG_MODELS); do $(INSTALL_BIG) $(HOST_B)/models/$$m $(DESTDIR)$(AVB_DATADIR)/models/$$m || exit 1; done
	$(INSTALL_BIG) $(HOST_B)/basis/face.avbs $(DESTDIR)$(AVB_DATADIR)/basis/face.avbs
	$(INSTALL_BIG) $(HOST_B)/default-capture.pcap $(DESTDIR)$(AVB_DATADIR)/default-capture.pcap
	$(INSTALL) -m 0644 $(PKG_DOCS) $(DESTDIR)$(AVB_DOCDIR)/
	$(INSTALL) -m 0644 LICENSE $(DESTDIR)$(AVB_DOCDIR)/copyright
	@# the settings: kept when there (an administrator's file); a kiosk board's replays nothing
	if [ -e $(DESTDIR)$(AVB_CONFDIR)/avatarbox.conf ]; then \
	    echo "keeping $(DESTDIR)$(AVB_CONFDIR)/avatarbox.conf (the shipped one: $(AVB_DATADIR)/avatarbox.conf.dist)"; \
	    $(INSTALL) -m 0644 config/avatarbox.conf $(DESTDIR)$(AVB_DATADIR)/avatarbox.conf.dist; \
	else sed -e '' $(if $(filter 1,$(KIOSK)),-e 's/^source = replay$$/source = kinect/' -e 's/^realtime = false$$/realtime = true/') \
	    config/avatarbox.conf >$(DESTDIR)$(AVB_CONFDIR)/avatarbox.conf && chmod 0644 $(DESTDIR)$(AVB_CONFDIR)/avatarbox.conf; fi
	$(INSTALL) -m 0644 $(PKG_RULES) $(DESTDIR)$(UDEVRULESDIR)/
	$(INSTALL) -m 0644 board/common/blacklist-gspca-kinect.conf $(DESTDIR)$(MODPROBEDIR)/avatarbox-blacklist-gspca-kinect.conf
	$(INSTALL) -m 0644 board/common/avatarbox-usbfs.conf $(DESTDIR)$(TMPFILESDIR)/avatarbox-usbfs.conf
	sed -e 's#/usr/bin/avatarbox #$(BINDIR)/avatarbox #' -e 's#/usr/share/doc/avatarbox/#$(AVB_DOCDIR)/#' \
	    -e 's#/etc/avatarbox#$(AVB_CONFDIR)#g' board/common/avatarbox.service >$(DESTDIR)$(SYSTEMDUNITDIR)/avatarbox.service
	chmod 0644 $(DESTDIR)$(SYSTEMDUNITDIR)/avatarbox.service

# Removes what install put there; the settings file only when it is the shipped one unchanged.
uninstall:
	rm -f $(DESTDIR)$(BINDIR)/avatarbox $(DESTDIR)$(AVB_LIBDIR)/libusb-replay.so $(DESTDIR)$(AVB_LIBDIR)/avatarbox-cv.so
	rm -f $(addprefix $(DESTDIR)$(AVB_DATADIR)/models/,$(PKG_MODELS)) $(DESTDIR)$(AVB_DATADIR)/basis/face.avbs \
	    $(DESTDIR)$(AVB_DATADIR)/default-capture.pcap $(DESTDIR)$(AVB_DATADIR)/avatarbox.conf.dist
	rm -f $(addprefix $(DESTDIR)$(AVB_DOCDIR)/,$(notdir $(PKG_DOCS)) copyright)
	rm -f $(addprefix $(DESTDIR)$(UDEVRULESDIR)/,$(notdir $(PKG_RULES))) \
	    $(DESTDIR)$(MODPROBEDIR)/avatarbox-blacklist-gspca-kinect.conf $(DESTDIR)$(TMPFILESDIR)/avatarbox-usbfs.conf \
	    $(DESTDIR)$(SYSTEMDUNITDIR)/avatarbox.service
	c=$(DESTDIR)$(AVB_CONFDIR)/avatarbox.conf; \
	if [ -e $$c ]; then sed -e '' $(if $(filter 1,$(KIOSK)),-e 's/^source = replay$$/source = kinect/' -e 's/^realtime = false$$/realtime = true/') \
	    config/avatarbox.conf | cmp -s - $$c && rm -f $$c || echo "keeping $$c (changed)"; fi
	-rmdir $(DESTDIR)$(AVB_DATADIR)/models $(DESTDIR)$(AVB_DATADIR)/basis $(DESTDIR)$(AVB_DATADIR) \
	    $(DESTDIR)$(AVB_LIBDIR) $(DESTDIR)$(AVB_DOCDIR) $(DESTDIR)$(AVB_CONFDIR) 2>/dev/null

# make deb [BOARD=rpi4]: $(B)/deb/avatarbox_VERSION_ARCH.deb, ARCH from the board's compiler.
DEB_ARCH = $(if $(filter aarch64-%,$(notdir $(CC))),arm64,$(shell dpkg --print-architecture))
deb: $(B)/avatarbox $(B)/libusb-replay.so $(PKG_CV) $(PKG_DATA)
	@rm -rf $(B)/deb/stage && mkdir -p $(B)/deb
	@$(MAKE) --no-print-directory install PREFIX=/usr SYSCONFDIR=/etc DESTDIR=$(abspath $(B)/deb/stage)/debian/avatarbox \
	    "INSTALL_BIG=ln -f" >$(B)/deb/install.log || { cat $(B)/deb/install.log; exit 1; }
	pkg/mkdeb.sh $(B)/deb/stage $(DEB_ARCH) $(AVB_VERSION_STR) $(DEB_COMPRESS) $(B)/deb
