# Installing commap's programs on a robot laptop:
#   make install-robot [PREFIX=/usr/local] [DESTDIR=]
# installs every program that is built in $(BUILD)/ (nothing is built here; `make` first) into
# $(PREFIX)/bin and the Kobuki udev rule hal/deploy/99-kobuki.rules, then reloads udev when it
# is running and DESTDIR is empty. The firmware binary and its systemd unit come with the
# firmware; until then there is no service to install.
#   make install-check
# runs install-robot into a scratch DESTDIR and checks what landed there (no root needed).

PREFIX          ?= /usr/local
DESTDIR         ?=
UDEV_RULESDIR   ?= /etc/udev/rules.d
INSTALL_TOOLS    = $(TOOLS)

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
	if [ -z "$(DESTDIR)" ]; then \
	  if command -v udevadm >/dev/null 2>&1 && [ -d /run/udev ]; then \
	    udevadm control --reload-rules && udevadm trigger --action=add --subsystem-match=tty && \
	    echo "install-robot: udev rules reloaded"; \
	  else echo "install-robot: udev is not running here; the rule applies at next boot"; fi; \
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
	test ! -e "$$d/etc/systemd" || { echo "install-check: a systemd unit was installed, but there is no firmware yet"; exit 1; }; \
	grep -q 'DESTDIR set, nothing reloaded' "$$d.log" || { echo "install-check: reload not skipped"; exit 1; }; \
	rm -f "$$d.log"; \
	echo "install-check: ok ($$(find "$$d" -type f | wc -l) files under DESTDIR, PREFIX=/opt/commap)"
