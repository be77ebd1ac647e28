// deploy/lcm-spy --capture: opens lcm-spy's real window (Debian's lcm.spy.Spy, unchanged),
// lets it listen for a while, then writes what the window shows and exits: the channel
// table as the window's JTable holds it (channels.tsv: one row per channel, the table's own
// columns), a screenshot of the window taken from the display (spy.png), and, for every
// channel whose name ends with one of the --fields nouns, lcm-spy's field view of its
// latest message (fields_<NOUN>.png). It sits in package lcm.spy to reach the window's
// table and its viewer (package-private in lcm.jar 1.3.1). Needs a display (Xvfb will do).
package lcm.spy;

import java.awt.Rectangle;
import java.awt.Robot;
import java.awt.image.BufferedImage;
import java.io.File;
import java.io.PrintWriter;
import java.util.ArrayList;
import java.util.List;
import javax.imageio.ImageIO;
import javax.swing.JFrame;
import javax.swing.JTable;
import javax.swing.SwingUtilities;

public class SpyCapture {
  public static void main(String[] args) throws Exception {
    String url = null;
    double seconds = 5;
    String out = ".";
    List<String> fields = new ArrayList<>();
    for (int i = 0; i < args.length; ++i) {
      if (args[i].startsWith("--lcm-url=")) url = args[i].substring("--lcm-url=".length());
      else if (args[i].equals("--after")) seconds = Double.parseDouble(args[++i]);
      else if (args[i].equals("--out")) out = args[++i];
      else if (args[i].equals("--fields")) for (String f : args[++i].split(",")) if (!f.isEmpty()) fields.add(f);
      else {
        System.err.println("SpyCapture: unknown argument " + args[i]);
        System.exit(2);
      }
    }
    final Spy spy = new Spy(url);
    System.err.println("lcm-spy capture: listening");
    Thread.sleep((long) (seconds * 1000));
    final File dir = new File(out);
    dir.mkdirs();
    // The table as the window shows it, read on the Swing thread.
    final StringBuilder tsv = new StringBuilder();
    SwingUtilities.invokeAndWait(() -> {
      JTable t = spy.channelTable;
      for (int c = 0; c < t.getColumnCount(); ++c) tsv.append(c > 0 ? "\t" : "").append(t.getColumnName(c));
      tsv.append("\n");
      for (int r = 0; r < t.getRowCount(); ++r) {
        for (int c = 0; c < t.getColumnCount(); ++c) {
          Object v = t.getValueAt(r, c);
          tsv.append(c > 0 ? "\t" : "").append(v == null ? "" : v.toString().trim());
        }
        tsv.append("\n");
      }
    });
    try (PrintWriter w = new PrintWriter(new File(dir, "channels.tsv"), "UTF-8")) {
      w.print(tsv);
    }
    Robot robot = new Robot();
    JFrame main = (JFrame) SwingUtilities.getWindowAncestor(spy.channelTable);
    SwingUtilities.invokeAndWait(() -> {  // wide enough for a run's channel names, tall enough for its rows
      main.setSize(1150, 110 + 18 * spy.channelTable.getRowCount());
      spy.channelTable.getColumnModel().getColumn(0).setPreferredWidth(300);
      main.validate();
    });
    Thread.sleep(500);
    ImageIO.write(Shot(robot, main), "png", new File(dir, "spy.png"));
    for (String noun : fields) {
      ChannelData cd = null;
      for (ChannelData d : spy.channelList) if (d.name.endsWith("_" + noun)) cd = d;
      if (cd == null || cd.cls == null) {
        System.err.println("lcm-spy capture: no decoded channel ending in _" + noun);
        continue;
      }
      final ChannelData target = cd;
      SwingUtilities.invokeAndWait(() -> spy.createViewer(target));
      Thread.sleep(1500);  // a few messages arrive and are drawn
      ImageIO.write(Shot(robot, target.viewerFrame), "png", new File(dir, "fields_" + noun + ".png"));
    }
    System.err.println("lcm-spy capture: wrote " + dir.getPath());
    System.exit(0);
  }

  // The window's pixels as the display shows them.
  static BufferedImage Shot(Robot robot, JFrame f) throws Exception {
    final Rectangle[] r = new Rectangle[1];
    SwingUtilities.invokeAndWait(() -> {
      f.toFront();
      r[0] = new Rectangle(f.getLocationOnScreen(), f.getSize());
    });
    Thread.sleep(300);
    return robot.createScreenCapture(r[0]);
  }
}
