# The C examples, built against libsurfzone (cargo build --release -p surfzone-c).
#   make            builds airy_peer and errors
#   make lib        builds the library first
ROOT    ?= ../..
LIBDIR  ?= $(ROOT)/target/release
CC      ?= cc
CFLAGS  ?= -O2 -Wall -Wextra -std=c11
CPPFLAGS += -D_DEFAULT_SOURCE -I$(ROOT)/client-sdk/c/include
LDLIBS  += -L$(LIBDIR) -lsurfzone -lm -Wl,-rpath,$(abspath $(LIBDIR))

all: airy_peer errors minimal_peer

airy_peer: airy_peer.c $(ROOT)/client-sdk/c/include/surfzone.h
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< $(LDLIBS)

errors: errors.c $(ROOT)/client-sdk/c/include/surfzone.h
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< $(LDLIBS)

lib:
	cargo build --release -p surfzone-c --manifest-path $(ROOT)/Cargo.toml

minimal_peer: minimal_peer.c $(ROOT)/client-sdk/c/include/surfzone.h
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< $(LDLIBS)

clean:
	rm -f airy_peer errors minimal_peer

.PHONY: all lib clean
