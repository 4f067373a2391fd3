# Installing commap on a robot laptop:
#   make install-robot [PREFIX=/usr/local] [DESTDIR=]
# installs $(BUILD)/commap and the command-line tools that are built (nothing is built here),
# the systemd unit hal/deploy/commap.service (ExecStart pointed at $(PREFIX)/bin/commap), the
# udev rule hal/deploy/99-kobuki.rules and the config folder /etc/commap, then reloads udev and
# systemd when they are running and DESTDIR is empty. It does not enable the service.
#   make install-check
# runs install-robot into a scratch DESTDIR and checks what landed there (no root needed).

PREFIX          ?= /usr/local
DESTDIR         ?=
SYSTEMD_UNITDIR ?= /etc/systemd/system
UDEV_RULESDIR   ?= /etc/udev/rules.d
COMMAP_CONFDIR  ?= /etc/commap
INSTALL_TOOLS   := commap commap-rssi kobuki-dump commap-map commap-world commap-sim commap-plan

.PHONY: install-robot install-check

install-robot:
	@set -e; \
	for t in $(INSTALL_TOOLS); do \
	  if [ -x "$(BUILD)/$$t" ]; then \
	    install -D -m 0755 "$(BUILD)/$$t" "$(DESTDIR)$(PREFIX)/bin/$$t"; \
	    echo "install-robot: $(DESTDIR)$(PREFIX)/bin/$$t"; \
	  elif [ "$$t" = commap ]; then \
	    echo "install-robot: $(BUILD)/commap is not built (make $(BUILD)/commap); the unit is installed without it"; \
	  fi; \
	done; \
	install -d -m 0755 "$(DESTDIR)$(SYSTEMD_UNITDIR)" "$(DESTDIR)$(UDEV_RULESDIR)" "$(DESTDIR)$(COMMAP_CONFDIR)"; \
	sed 's|/usr/local/bin/commap|$(PREFIX)/bin/commap|' hal/deploy/commap.service \
	  > "$(DESTDIR)$(SYSTEMD_UNITDIR)/commap.service"; \
	chmod 0644 "$(DESTDIR)$(SYSTEMD_UNITDIR)/commap.service"; \
	echo "install-robot: $(DESTDIR)$(SYSTEMD_UNITDIR)/commap.service"; \
	install -m 0644 hal/deploy/99-kobuki.rules "$(DESTDIR)$(UDEV_RULESDIR)/99-kobuki.rules"; \
	echo "install-robot: $(DESTDIR)$(UDEV_RULESDIR)/99-kobuki.rules"; \
	if [ -z "$(DESTDIR)" ]; then \
	  if command -v udevadm >/dev/null 2>&1 && [ -d /run/udev ]; then \
	    udevadm control --reload-rules && udevadm trigger --action=add --subsystem-match=tty && \
	    echo "install-robot: udev rules reloaded"; \
	  else echo "install-robot: udev is not running here; the rule applies at next boot"; fi; \
	  if command -v systemctl >/dev/null 2>&1 && [ -d /run/systemd/system ]; then \
	    systemctl daemon-reload && echo "install-robot: systemd reloaded; enable with: systemctl enable --now commap"; \
	  else echo "install-robot: systemd is not running here; nothing reloaded"; fi; \
	else echo "install-robot: DESTDIR set, nothing reloaded"; fi; \
	[ -f "$(DESTDIR)$(COMMAP_CONFDIR)/robot.toml" ] || \
	  echo "install-robot: write $(COMMAP_CONFDIR)/robot.toml before starting the service"

# Installs into a scratch folder with a non-default PREFIX and checks files, modes and the
# rewritten ExecStart; leaves nothing behind.
install-check:
	@set -e; d=$$(mktemp -d); trap 'rm -rf "$$d"' EXIT; \
	$(MAKE) --no-print-directory install-robot DESTDIR="$$d" PREFIX=/opt/commap > "$$d.log" 2>&1 || { cat "$$d.log"; exit 1; }; \
	u="$$d/etc/systemd/system/commap.service"; r="$$d/etc/udev/rules.d/99-kobuki.rules"; \
	test -f "$$u" || { echo "install-check: unit missing"; exit 1; }; \
	test "$$(stat -c %a "$$u")" = 644 || { echo "install-check: unit mode"; exit 1; }; \
	grep -qx 'ExecStart=/opt/commap/bin/commap --config /etc/commap/robot.toml' "$$u" || { echo "install-check: ExecStart not rewritten"; exit 1; }; \
	grep -qx 'Restart=always' "$$u" || { echo "install-check: Restart"; exit 1; }; \
	grep -q '^After=.*network' "$$u" || { echo "install-check: After=network"; exit 1; }; \
	cmp -s "$$r" hal/deploy/99-kobuki.rules || { echo "install-check: udev rule missing or different"; exit 1; }; \
	test -d "$$d/etc/commap" || { echo "install-check: /etc/commap missing"; exit 1; }; \
	if [ -x "$(BUILD)/commap" ]; then test -x "$$d/opt/commap/bin/commap" || { echo "install-check: binary"; exit 1; }; fi; \
	for t in $(INSTALL_TOOLS); do if [ -x "$(BUILD)/$$t" ]; then cmp -s "$(BUILD)/$$t" "$$d/opt/commap/bin/$$t" || { echo "install-check: $$t"; exit 1; }; fi; done; \
	grep -q 'DESTDIR set, nothing reloaded' "$$d.log" || { echo "install-check: reload not skipped"; exit 1; }; \
	rm -f "$$d.log"; \
	echo "install-check: ok ($$(find "$$d" -type f | wc -l) files under DESTDIR, PREFIX=/opt/commap)"
