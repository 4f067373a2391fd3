# Installing commap's programs on a robot laptop:
#   make install-robot [PREFIX=/usr/local] [DESTDIR=]
# installs every program that is built in $(BUILD)/ (nothing is built here; `make` first),
# the robot binary $(BUILD)/commap among them, into $(PREFIX)/bin; the Kobuki udev rule
# hal/deploy/99-kobuki.rules; the systemd unit hal/deploy/commap.service into $(SYSTEMD_UNITDIR)
# (its paths set to $(PREFIX)/bin and $(CONFDIR)); and the example config as
# $(CONFDIR)/robot.toml.example. With DESTDIR empty it then reloads udev and systemd where they
# run. It enables nothing: the robot needs its robot.toml and team key first (firmware/README.md).
#   make install-check
# runs install-robot into a scratch DESTDIR and checks what landed there (no root needed).

PREFIX          ?= /usr/local
DESTDIR         ?=
UDEV_RULESDIR   ?= /etc/udev/rules.d
SYSTEMD_UNITDIR ?= /etc/systemd/system
CONFDIR         ?= /etc/commap
INSTALL_TOOLS    = $(TOOLS) commap
# The unit as installed: the binary and the config folder where this install puts them.
COMMAP_UNIT_SED  = -e 's|/usr/local/bin/commap|$(PREFIX)/bin/commap|g' -e 's|/etc/commap/|$(CONFDIR)/|g'

.PHONY: install-robot install-check

install-robot:
	@set -e; n=0; \
	for t in $(INSTALL_TOOLS); do \
	  if [ -x "$(BUILD)/$$t" ]; then \
	    install -D -m 0755 "$(BUILD)/$$t" "$(DESTDIR)$(PREFIX)/bin/$$t"; n=$$((n + 1)); \
	    echo "install-robot: $(DESTDIR)$(PREFIX)/bin/$$t"; \
	  else echo "install-robot: $(BUILD)/$$t is not built (run make first); skipped"; fi; \
	done; \
	[ $$n -gt 0 ] || { echo "install-robot: nothing is built in $(BUILD)/; run make first" >&2; exit 1; }; \
	install -d -m 0755 "$(DESTDIR)$(UDEV_RULESDIR)"; \
	install -m 0644 hal/deploy/99-kobuki.rules "$(DESTDIR)$(UDEV_RULESDIR)/99-kobuki.rules"; \
	echo "install-robot: $(DESTDIR)$(UDEV_RULESDIR)/99-kobuki.rules"; \
	install -d -m 0755 "$(DESTDIR)$(SYSTEMD_UNITDIR)"; \
	u="$(DESTDIR)$(SYSTEMD_UNITDIR)/commap.service"; \
	sed $(COMMAP_UNIT_SED) hal/deploy/commap.service > "$$u.tmp" && chmod 0644 "$$u.tmp" && mv -f "$$u.tmp" "$$u"; \
	echo "install-robot: $$u"; \
	[ -x "$(BUILD)/commap" ] || echo "install-robot: the unit waits for $(PREFIX)/bin/commap (not built yet)"; \
	install -d -m 0755 "$(DESTDIR)$(CONFDIR)"; \
	install -m 0644 firmware/config/example-robot.toml "$(DESTDIR)$(CONFDIR)/robot.toml.example"; \
	echo "install-robot: $(DESTDIR)$(CONFDIR)/robot.toml.example"; \
	if [ -z "$(DESTDIR)" ]; then \
	  if command -v udevadm >/dev/null 2>&1 && [ -d /run/udev ]; then \
	    udevadm control --reload-rules && udevadm trigger --action=add --subsystem-match=tty && \
	    echo "install-robot: udev rules reloaded"; \
	  else echo "install-robot: udev is not running here; the rule applies at next boot"; fi; \
	  if command -v systemctl >/dev/null 2>&1 && [ -d /run/systemd/system ]; then \
	    systemctl daemon-reload && echo "install-robot: systemd reloaded; with $(CONFDIR)/robot.toml and team.key in place: systemctl enable --now commap"; \
	  else echo "install-robot: systemd is not running here; the unit is there for the next boot"; fi; \
	else echo "install-robot: DESTDIR set, nothing reloaded"; fi

# Installs into a scratch folder with a non-default PREFIX and checks files and modes; leaves
# nothing behind.
install-check:
	@set -e; d=$$(mktemp -d); trap 'rm -rf "$$d"' EXIT; \
	$(MAKE) --no-print-directory install-robot DESTDIR="$$d" PREFIX=/opt/commap > "$$d.log" 2>&1 || { cat "$$d.log"; exit 1; }; \
	r="$$d/etc/udev/rules.d/99-kobuki.rules"; \
	cmp -s "$$r" hal/deploy/99-kobuki.rules || { echo "install-check: udev rule missing or different"; exit 1; }; \
	test "$$(stat -c %a "$$r")" = 644 || { echo "install-check: rule mode"; exit 1; }; \
	for t in $(INSTALL_TOOLS); do if [ -x "$(BUILD)/$$t" ]; then \
	  cmp -s "$(BUILD)/$$t" "$$d/opt/commap/bin/$$t" || { echo "install-check: $$t"; exit 1; }; \
	  test "$$(stat -c %a "$$d/opt/commap/bin/$$t")" = 755 || { echo "install-check: $$t mode"; exit 1; }; fi; done; \
	u="$$d/etc/systemd/system/commap.service"; \
	sed -e 's|/usr/local/bin/commap|/opt/commap/bin/commap|g' hal/deploy/commap.service | cmp -s - "$$u" || { echo "install-check: systemd unit missing or different"; exit 1; }; \
	test "$$(stat -c %a "$$u")" = 644 || { echo "install-check: unit mode"; exit 1; }; \
	grep -qx 'ExecStart=/opt/commap/bin/commap --config /etc/commap/robot.toml --team-key %d/team.key' "$$u" || { echo "install-check: unit ExecStart does not run PREFIX/bin/commap"; exit 1; }; \
	grep -qx 'ExecStopPost=/opt/commap/bin/commap --stop-base --config /etc/commap/robot.toml' "$$u" || { echo "install-check: unit ExecStopPost does not stop the base"; exit 1; }; \
	for k in 'Type=notify' 'WatchdogSec=1s' 'Restart=on-failure' 'After=network-online.target' 'DynamicUser=yes' 'SupplementaryGroups=dialout' 'DeviceAllow=char-ttyUSB rw'; do \
	  grep -qx "$$k" "$$u" || { echo "install-check: unit lacks $$k"; exit 1; }; done; \
	grep -q '^RestrictAddressFamilies=.*AF_NETLINK' "$$u" && grep -q '^RestrictAddressFamilies=.*AF_INET' "$$u" || { echo "install-check: unit blocks netlink or UDP"; exit 1; }; \
	if command -v systemd-analyze >/dev/null 2>&1; then \
	  mkdir "$$d/verify" && sed 's|^ExecStart=[^ ]*|ExecStart=/bin/true|; s|^ExecStopPost=[^ ]*|ExecStopPost=/bin/true|; s|^ConditionFileIsExecutable=.*|ConditionFileIsExecutable=/bin/true|' "$$u" > "$$d/verify/commap.service"; \
	  v=$$(systemd-analyze verify "$$d/verify/commap.service" 2>&1) && [ -z "$$v" ] || { echo "install-check: systemd-analyze verify: $$v"; exit 1; }; \
	  rm -rf "$$d/verify"; fi; \
	e="$$d/etc/commap/robot.toml.example"; \
	cmp -s "$$e" firmware/config/example-robot.toml || { echo "install-check: example config missing or different"; exit 1; }; \
	test "$$(stat -c %a "$$e")" = 644 || { echo "install-check: example config mode"; exit 1; }; \
	grep -q 'DESTDIR set, nothing reloaded' "$$d.log" || { echo "install-check: reload not skipped"; exit 1; }; \
	rm -f "$$d.log"; \
	echo "install-check: ok ($$(find "$$d" -type f | wc -l) files under DESTDIR, PREFIX=/opt/commap)"
