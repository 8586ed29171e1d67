//! Transports: UDP, TCP and serial links carrying MAVLink bytes.
//!
//! URLs follow the `mavlink` crate's forms, and MAVSDK's where they differ:
//! `udpin:HOST:PORT` (listen; reply to whoever sent last), `udpout:HOST:PORT`
//! (send there), `tcpin:HOST:PORT` (listen for one client at a time),
//! `tcpout:HOST:PORT` (connect), `serial:DEVICE:BAUD`; also
//! `udp://HOST:PORT` or `udp://:PORT` (listen, as MAVSDK), `udpin://`,
//! `udpout://`, `tcp://HOST:PORT` (connect) and `serial:///dev/ttyACM0:57600`.

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs, UdpSocket};
use std::time::{Duration, Instant};

/// A link that cannot be opened or used.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The URL is not one of the forms this module knows.
    #[error("bad MAVLink URL `{url}`: {reason} (expected udpin:HOST:PORT, udpout:HOST:PORT, tcpin:HOST:PORT, tcpout:HOST:PORT or serial:DEVICE:BAUD)")]
    BadUrl {
        /// The URL given.
        url: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The operating system refused.
    #[error("MAVLink link `{url}`: {source}")]
    Io {
        /// The URL of the link.
        url: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// The serial port could not be opened.
    #[error("MAVLink link `{url}`: {message}")]
    Serial {
        /// The URL of the link.
        url: String,
        /// The error.
        message: String,
    },
}

/// Where a link goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Endpoint {
    /// Listen for UDP datagrams at this address; send to the last sender.
    UdpIn(SocketAddr),
    /// Send UDP datagrams to this address (and receive the replies).
    UdpOut(SocketAddr),
    /// Listen for a TCP client at this address.
    TcpIn(SocketAddr),
    /// Connect to a TCP server at this address.
    TcpOut(SocketAddr),
    /// A serial device at a baud rate.
    Serial {
        /// Device path.
        path: String,
        /// Baud rate, bit/s.
        baud: u32,
    },
}

fn bad(url: &str, reason: &str) -> LinkError {
    LinkError::BadUrl {
        url: url.to_string(),
        reason: reason.to_string(),
    }
}

fn socket_addr(url: &str, hostport: &str) -> Result<SocketAddr, LinkError> {
    let hp = if hostport.starts_with(':') {
        format!("0.0.0.0{hostport}")
    } else {
        hostport.to_string()
    };
    hp.to_socket_addrs()
        .map_err(|e| bad(url, &format!("cannot resolve `{hostport}`: {e}")))?
        .next()
        .ok_or_else(|| bad(url, &format!("`{hostport}` resolves to no address")))
}

impl Endpoint {
    /// Parses a link URL.
    ///
    /// ```
    /// use escapefield_mavlink::link::Endpoint;
    /// let e = Endpoint::parse("udpin:127.0.0.1:14540").unwrap();
    /// assert_eq!(e, Endpoint::UdpIn("127.0.0.1:14540".parse().unwrap()));
    /// assert!(matches!(Endpoint::parse("serial:/dev/ttyUSB0:921600").unwrap(),
    ///     Endpoint::Serial { baud: 921600, .. }));
    /// assert!(Endpoint::parse("carrier-pigeon:1").is_err());
    /// ```
    pub fn parse(url: &str) -> Result<Endpoint, LinkError> {
        let (scheme, rest) = url.split_once(':').ok_or_else(|| bad(url, "no scheme"))?;
        let rest = rest.strip_prefix("//").unwrap_or(rest);
        match scheme {
            "udpin" | "udp" => Ok(Endpoint::UdpIn(socket_addr(url, rest)?)),
            "udpout" => Ok(Endpoint::UdpOut(socket_addr(url, rest)?)),
            "tcpin" => Ok(Endpoint::TcpIn(socket_addr(url, rest)?)),
            "tcpout" | "tcp" => Ok(Endpoint::TcpOut(socket_addr(url, rest)?)),
            "serial" => {
                let (path, baud) = rest
                    .rsplit_once(':')
                    .ok_or_else(|| bad(url, "serial needs DEVICE:BAUD"))?;
                let baud: u32 = baud
                    .parse()
                    .map_err(|_| bad(url, &format!("baud rate `{baud}` is not a number")))?;
                if path.is_empty() || baud == 0 {
                    return Err(bad(url, "serial needs a device and a non-zero baud rate"));
                }
                Ok(Endpoint::Serial {
                    path: path.to_string(),
                    baud,
                })
            }
            _ => Err(bad(url, &format!("unknown scheme `{scheme}`"))),
        }
    }

    /// Whether this transport carries datagrams (each read is whole frames).
    pub fn is_datagram(&self) -> bool {
        matches!(self, Endpoint::UdpIn(_) | Endpoint::UdpOut(_))
    }
}

enum Transport {
    Udp {
        socket: UdpSocket,
        peer: Option<SocketAddr>,
        learn_peer: bool,
        last_from: Option<SocketAddr>,
    },
    TcpOut(TcpStream),
    TcpIn {
        listener: TcpListener,
        client: Option<TcpStream>,
    },
    Serial(Box<dyn serialport::SerialPort>),
}

/// An open link.
pub struct Link {
    url: String,
    datagram: bool,
    transport: Transport,
    buf: Vec<u8>,
    /// Bytes that could not be sent (no peer yet, or the OS refused).
    dropped_sends: u64,
}

/// Socket buffer size asked for on UDP links, bytes (a 3-D lidar scan sent
/// unthinned is a burst of a few hundred kB; the kernel caps it at `net.core.rmem_max`).
pub const UDP_BUFFER_BYTES: usize = 4 << 20;

/// A UDP socket bound to `addr`, non-blocking, with large buffers (best effort).
fn udp_socket(addr: SocketAddr) -> std::io::Result<UdpSocket> {
    let socket = UdpSocket::bind(addr)?;
    socket.set_nonblocking(true)?;
    let r = socket2::SockRef::from(&socket);
    let _ = r.set_recv_buffer_size(UDP_BUFFER_BYTES);
    let _ = r.set_send_buffer_size(UDP_BUFFER_BYTES);
    Ok(socket)
}

/// Sleep between two polls of a socket with nothing to read.
pub const POLL_SLEEP: Duration = Duration::from_micros(200);

impl Link {
    /// Opens the link `url`.
    pub fn open(url: &str) -> Result<Link, LinkError> {
        let endpoint = Endpoint::parse(url)?;
        let io = |source| LinkError::Io {
            url: url.to_string(),
            source,
        };
        let transport = match &endpoint {
            Endpoint::UdpIn(addr) => {
                let socket = udp_socket(*addr).map_err(io)?;
                Transport::Udp {
                    socket,
                    peer: None,
                    learn_peer: true,
                    last_from: None,
                }
            }
            Endpoint::UdpOut(addr) => {
                let local: SocketAddr = if addr.ip().is_loopback() {
                    SocketAddr::new(addr.ip(), 0)
                } else if addr.is_ipv4() {
                    SocketAddr::from(([0, 0, 0, 0], 0))
                } else {
                    SocketAddr::from(([0u16; 8], 0))
                };
                let socket = udp_socket(local).map_err(io)?;
                Transport::Udp {
                    socket,
                    peer: Some(*addr),
                    learn_peer: false,
                    last_from: None,
                }
            }
            Endpoint::TcpOut(addr) => {
                let s = TcpStream::connect_timeout(addr, Duration::from_secs(5)).map_err(io)?;
                s.set_nodelay(true).map_err(io)?;
                s.set_nonblocking(true).map_err(io)?;
                Transport::TcpOut(s)
            }
            Endpoint::TcpIn(addr) => {
                let listener = TcpListener::bind(addr).map_err(io)?;
                listener.set_nonblocking(true).map_err(io)?;
                Transport::TcpIn {
                    listener,
                    client: None,
                }
            }
            Endpoint::Serial { path, baud } => {
                let port = serialport::new(path, *baud)
                    .timeout(Duration::from_millis(1))
                    .open()
                    .map_err(|e| LinkError::Serial {
                        url: url.to_string(),
                        message: e.to_string(),
                    })?;
                Transport::Serial(port)
            }
        };
        Ok(Link {
            url: url.to_string(),
            datagram: endpoint.is_datagram(),
            transport,
            buf: vec![0u8; 65536],
            dropped_sends: 0,
        })
    }

    /// The URL this link was opened with.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// Whether each received chunk is a whole datagram.
    pub fn is_datagram(&self) -> bool {
        self.datagram
    }

    /// The local address of a UDP or TCP link.
    pub fn local_addr(&self) -> Option<SocketAddr> {
        match &self.transport {
            Transport::Udp { socket, .. } => socket.local_addr().ok(),
            Transport::TcpOut(s) => s.local_addr().ok(),
            Transport::TcpIn { listener, .. } => listener.local_addr().ok(),
            Transport::Serial(_) => None,
        }
    }

    /// Sends that could not go out so far (no peer known yet, or refused).
    pub fn dropped_sends(&self) -> u64 {
        self.dropped_sends
    }

    /// The sender of the datagram [`Link::recv`] returned last (`None` on a
    /// stream link or before any datagram).
    pub fn last_sender(&self) -> Option<SocketAddr> {
        match &self.transport {
            Transport::Udp { last_from, .. } => *last_from,
            _ => None,
        }
    }

    /// On a `udpin` link, sends from now on only to `addr` (the autopilot,
    /// once its HEARTBEAT came from there), whoever else sends to the port;
    /// nothing on other links.
    pub fn lock_peer(&mut self, addr: SocketAddr) {
        if let Transport::Udp {
            peer, learn_peer, ..
        } = &mut self.transport
        {
            if *learn_peer {
                *peer = Some(addr);
                *learn_peer = false;
            }
        }
    }

    /// Whether there is someone to send to.
    pub fn has_peer(&self) -> bool {
        match &self.transport {
            Transport::Udp { peer, .. } => peer.is_some(),
            Transport::TcpIn { client, .. } => client.is_some(),
            _ => true,
        }
    }

    /// Waits up to `timeout` for bytes and returns them (empty on time-out).
    /// A datagram link returns one datagram per call. Errors of the moment
    /// (a peer that went away, an interrupted call) return no bytes, never
    /// an error: a link only fails when it is opened.
    ///
    /// Sockets are polled without blocking, sleeping [`POLL_SLEEP`] between
    /// tries: a socket time-out would be rounded up to the kernel's tick
    /// (several ms), too coarse for a simulator running faster than real time.
    pub fn recv(&mut self, timeout: Duration) -> &[u8] {
        let until = Instant::now() + timeout;
        loop {
            let n = self.try_recv();
            let now = Instant::now();
            if n > 0 || now >= until {
                return &self.buf[..n];
            }
            std::thread::sleep((until - now).min(POLL_SLEEP));
        }
    }

    /// One try at reading, without waiting (serial waits up to 1 ms); the byte count.
    fn try_recv(&mut self) -> usize {
        match &mut self.transport {
            Transport::Udp {
                socket,
                peer,
                learn_peer,
                last_from,
            } => match socket.recv_from(&mut self.buf) {
                Ok((n, from)) => {
                    if *learn_peer {
                        *peer = Some(from);
                    }
                    *last_from = Some(from);
                    n
                }
                Err(_) => 0,
            },
            Transport::TcpOut(s) => read_some(s, &mut self.buf),
            Transport::TcpIn { listener, client } => {
                if client.is_none() {
                    if let Ok((s, _)) = listener.accept() {
                        let _ = s.set_nonblocking(true);
                        let _ = s.set_nodelay(true);
                        *client = Some(s);
                    }
                }
                match client {
                    Some(s) => match s.read(&mut self.buf) {
                        Ok(0) => {
                            *client = None;
                            0
                        }
                        Ok(n) => n,
                        Err(e) if is_transient(&e) => 0,
                        Err(_) => {
                            *client = None;
                            0
                        }
                    },
                    None => 0,
                }
            }
            Transport::Serial(port) => read_some(port, &mut self.buf),
        }
    }

    /// Sends bytes (one datagram on UDP). Returns whether they went out.
    pub fn send(&mut self, bytes: &[u8]) -> bool {
        let ok = match &mut self.transport {
            Transport::Udp { socket, peer, .. } => match peer {
                Some(p) => socket.send_to(bytes, *p).is_ok(),
                None => false,
            },
            Transport::TcpOut(s) => write_all_patiently(s, bytes),
            Transport::TcpIn { client, .. } => match client {
                Some(s) => {
                    let ok = write_all_patiently(s, bytes);
                    if !ok {
                        *client = None;
                    }
                    ok
                }
                None => false,
            },
            Transport::Serial(port) => port.write_all(bytes).is_ok(),
        };
        if !ok {
            self.dropped_sends += 1;
        }
        ok
    }
}

/// Writes all of `bytes` to a non-blocking stream, waiting up to 100 ms
/// while its buffer is full.
fn write_all_patiently<W: Write>(w: &mut W, mut bytes: &[u8]) -> bool {
    let until = Instant::now() + Duration::from_millis(100);
    while !bytes.is_empty() {
        match w.write(bytes) {
            Ok(0) => return false,
            Ok(n) => bytes = &bytes[n..],
            Err(e) if is_transient(&e) && Instant::now() < until => std::thread::sleep(POLL_SLEEP),
            Err(_) => return false,
        }
    }
    true
}

fn is_transient(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
    )
}

fn read_some<R: Read + ?Sized>(r: &mut R, buf: &mut [u8]) -> usize {
    match r.read(buf) {
        Ok(0) => {
            // A closed TCP peer: do not spin.
            std::thread::sleep(Duration::from_millis(5));
            0
        }
        Ok(n) => n,
        Err(e) if is_transient(&e) => 0,
        Err(_) => {
            // A closed TCP peer or an unplugged device: do not spin.
            std::thread::sleep(Duration::from_millis(5));
            0
        }
    }
}
